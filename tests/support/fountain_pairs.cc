#include "tests/support/fountain_pairs.h"

#include <gtest/gtest.h>

#include <algorithm>
#include <chrono>
#include <cstdio>
#include <memory>
#include <thread>
#include <vector>

#include "features/geometry/two_view_verification.h"
#include "features/matching/matcher.h"
#include "tests/support/strecha_data.h"

namespace vantage {
namespace testing_data {

namespace {

// Neighbours must verify with at least this many inliers.
constexpr int kTrustedInliers = 40;

}  // namespace

void CheckFountainPairs(int max_image_size, int max_features) {
  std::vector<int> all(11);
  for (int i = 0; i < 11; ++i) all[i] = i;
  const auto features =
      StrechaFeatures("fountain-P11", all, max_image_size, max_features);
  const Camera camera = StrechaCamera("fountain-P11");
  std::vector<std::unique_ptr<PreparedDescriptors>> prepared;
  for (const ImageFeatures* f : features) {
    prepared.push_back(PrepareDescriptors(f->descriptors));
  }
  struct Result {
    int i, j;
    TwoViewGeometry geometry;
    double rotation_error = 0, translation_error = 0, seconds = 0;
  };
  std::vector<Result> results;
  for (int i = 0; i < 11; ++i) {
    for (int j = i + 1; j < 11; ++j) {
      Result r;
      r.i = i;
      r.j = j;
      results.push_back(r);
    }
  }
  // Every pair, on two threads across pairs as the matching stage does.
  auto work = [&](size_t first) {
    for (size_t k = first; k < results.size(); k += 2) {
      Result& r = results[k];
      const auto matches =
          MatchDescriptors(*prepared[r.i], *prepared[r.j], MatchOptions());
      const auto start = std::chrono::steady_clock::now();
      r.geometry =
          VerifyPair(features[r.i]->keypoints, features[r.j]->keypoints,
                     matches, &camera, &camera, VerificationOptions());
      r.seconds = std::chrono::duration<double>(
                      std::chrono::steady_clock::now() - start)
                      .count();
      Eigen::Matrix3d R;
      Eigen::Vector3d t;
      GroundTruthRelativePose(StrechaPose("fountain-P11", r.i),
                              StrechaPose("fountain-P11", r.j), &R, &t);
      r.rotation_error = RotationAngleDeg(r.geometry.R.transpose() * R);
      r.translation_error = AngleBetweenDeg(r.geometry.t, t);
    }
  };
  std::thread helper(work, 1);
  work(0);
  helper.join();

  std::vector<double> rotation, translation;
  double seconds = 0;
  int with_pose = 0;
  for (const Result& r : results) {
    seconds += r.seconds;
    const TwoViewGeometry& g = r.geometry;
    // Neighbours and second neighbours share most of the scene.
    if (r.j - r.i <= 2) {
      EXPECT_EQ(g.type, TwoViewGeometryType::kCalibrated)
          << r.i << "-" << r.j << ": " << ToString(g.type);
      EXPECT_GE(g.num_inliers_E, kTrustedInliers) << r.i << "-" << r.j;
    }
    if (!g.has_relative_pose) {
      std::printf(
          "rejected pair %d-%d: %d E inliers, rotation std %.3f deg (error "
          "%.2f deg)\n",
          r.i, r.j, g.num_inliers_E, g.rotation_std_deg, r.rotation_error);
      continue;
    }
    ++with_pose;
    // No pure rotations in this set.
    EXPECT_NE(g.type, TwoViewGeometryType::kPanoramic) << r.i << "-" << r.j;
    // Every verified pair: weak ones (few inliers, wide baseline) are
    // rejected by their rotation uncertainty rather than kept with a
    // wrong pose.
    EXPECT_FALSE(g.inlier_matches.empty()) << r.i << "-" << r.j;
    rotation.push_back(r.rotation_error);
    translation.push_back(r.translation_error);
    EXPECT_LT(r.rotation_error, 0.5) << r.i << "-" << r.j;
    EXPECT_LT(r.translation_error, 2.0) << r.i << "-" << r.j;
  }
  ASSERT_FALSE(rotation.empty());
  auto median = [](std::vector<double> v) {
    std::nth_element(v.begin(), v.begin() + v.size() / 2, v.end());
    return v[v.size() / 2];
  };
  std::printf(
      "fountain-P11 (%d px, %d features): %d of %zu pairs verified with a "
      "pose: rotation error median %.3f max %.3f deg, "
      "translation error median %.3f max %.3f deg; verification %.3f s per "
      "pair\n",
      max_image_size, max_features, with_pose, results.size(), median(rotation),
      *std::max_element(rotation.begin(), rotation.end()), median(translation),
      *std::max_element(translation.begin(), translation.end()),
      seconds / results.size());
}

}  // namespace testing_data
}  // namespace vantage
