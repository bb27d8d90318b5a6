// The focal-length check on synthetic orbits with known focal length: the
// data's estimate, a wrong prior replaced, a right one kept, and the same
// verdicts at 640 and 3072 px.
#include "pipeline/stages/focal_self_calibration.h"

#include <gtest/gtest.h>

#include <Eigen/Geometry>
#include <cmath>
#include <random>

#include "features/geometry/two_view_verification.h"

namespace vantage {
namespace {

// Eight cameras on an arc of radius 8 around a ball of points, 12 degrees
// apart, at varying heights, each looking at a different spot near the
// centre (optical axes that all meet in one point leave the focal length
// undetermined by F: the classic degenerate case); the focal length is 0.9
// times the width, the noise 0.5 px at any width. Every pair within 40
// degrees is verified without intrinsics, as the matching stage does with
// no prior.
FocalCalibrationInput Orbit(int width, double prior_factor, uint32_t seed) {
  const double w = width, h = 0.75 * width, f = 0.9 * width;
  std::mt19937 rng(seed);
  std::uniform_real_distribution<double> unit(-1, 1);
  std::normal_distribution<double> noise(0, 0.5);
  std::vector<Eigen::Vector3d> points;
  while (points.size() < 600) {
    const Eigen::Vector3d p(unit(rng), unit(rng), unit(rng));
    if (p.norm() <= 1) points.push_back(2.0 * p);
  }
  constexpr int kCameras = 8;
  std::vector<Eigen::Matrix3d> rotations;
  std::vector<Eigen::Vector3d> centers;
  for (int i = 0; i < kCameras; ++i) {
    const double a = i * 12.0 * M_PI / 180;
    const Eigen::Vector3d c(8 * std::sin(a), 1.5 * std::sin(2.3 * a + 1),
                            -8 * std::cos(a));
    const Eigen::Vector3d target(1.2 * std::cos(5 * a), 0.9 * std::sin(7 * a),
                                 1.2 * std::sin(3 * a));
    const Eigen::Vector3d z = (target - c).normalized();
    const Eigen::Vector3d x = Eigen::Vector3d::UnitY().cross(z).normalized();
    Eigen::Matrix3d r;
    r.row(0) = x;
    r.row(1) = z.cross(x);
    r.row(2) = z;
    rotations.push_back(r);
    centers.push_back(c);
  }
  auto pixel = [&](int i, const Eigen::Vector3d& x) {
    const Eigen::Vector3d p = rotations[i] * (x - centers[i]);
    return Eigen::Vector2d(f * p.x() / p.z() + w / 2 + noise(rng),
                           f * p.y() / p.z() + h / 2 + noise(rng));
  };
  std::vector<std::vector<Keypoint>> keypoints(kCameras);
  for (int i = 0; i < kCameras; ++i) {
    for (const Eigen::Vector3d& x : points) {
      const Eigen::Vector2d p = pixel(i, x);
      keypoints[i].push_back(
          {static_cast<float>(p.x()), static_cast<float>(p.y())});
    }
  }
  FocalCalibrationInput input;
  Camera camera;
  camera.camera_id = 1;
  camera.model = CameraModelId::kSimpleRadial;
  camera.width = width;
  camera.height = static_cast<int>(h);
  camera.params = {prior_factor * f, w / 2, h / 2, 0};
  input.cameras[1] = camera;
  input.prior_known[1] = true;
  input.to_calibrate = {1};
  for (int i = 0; i < kCameras; ++i) {
    for (int j = i + 1; j < kCameras && j - i <= 3; ++j) {
      std::vector<FeatureMatch> matches;
      for (uint32_t k = 0; k < points.size(); ++k) matches.push_back({k, k});
      VerificationOptions options;
      options.seed = 100 * i + j;
      const TwoViewGeometry g = VerifyPair(keypoints[i], keypoints[j], matches,
                                           nullptr, nullptr, options);
      FocalPair p;
      p.camera1 = p.camera2 = 1;
      p.type = g.type;
      p.F = g.F;
      p.inliers = static_cast<int>(g.inlier_matches.size());
      for (const FeatureMatch& m : g.inlier_matches) {
        p.x1.emplace_back(keypoints[i][m.idx1].x, keypoints[i][m.idx1].y);
        p.x2.emplace_back(keypoints[j][m.idx2].x, keypoints[j][m.idx2].y);
      }
      input.pairs.push_back(p);
    }
  }
  return input;
}

TEST(FocalSelfCalibration, AWrongPriorIsReplacedByTheDataAtAnyResolution) {
  for (int width : {640, 3072}) {
    const double truth = 0.9 * width;
    const std::vector<FocalEstimate> e =
        CalibrateFocalLengths(Orbit(width, 1.4, 1));
    ASSERT_EQ(e.size(), 1u);
    std::cout << width << " px: prior " << e[0].prior_px << ", data "
              << e[0].data_px << " (truth " << truth << "), sharpness "
              << e[0].sharpness << ": " << e[0].decision << "\n";
    EXPECT_TRUE(e[0].replaced) << e[0].decision;
    EXPECT_FALSE(e[0].trusted);
    EXPECT_NEAR(e[0].data_px, truth, 0.03 * truth);
    EXPECT_GE(e[0].pairs_used, 3);
  }
}

TEST(FocalSelfCalibration, ARightPriorIsKept) {
  for (int width : {640, 3072}) {
    const std::vector<FocalEstimate> e =
        CalibrateFocalLengths(Orbit(width, 1.05, 2));
    ASSERT_EQ(e.size(), 1u);
    EXPECT_FALSE(e[0].replaced) << e[0].decision;
    EXPECT_TRUE(e[0].trusted) << e[0].decision;
  }
}

TEST(FocalSelfCalibration, WithTooFewPairsThePriorStands) {
  FocalCalibrationInput input = Orbit(1024, 1.4, 3);
  input.pairs.resize(2);
  const std::vector<FocalEstimate> e = CalibrateFocalLengths(input);
  ASSERT_EQ(e.size(), 1u);
  EXPECT_FALSE(e[0].replaced);
  EXPECT_EQ(e[0].data_px, 0);
  EXPECT_NE(e[0].decision.find("no estimate"), std::string::npos)
      << e[0].decision;
}

// The score itself: lowest at the true focal length for a pair whose F
// comes from exact correspondences.
TEST(FocalSelfCalibration, TheFitScoreIsLowestAtTheTrueFocalLength) {
  const FocalCalibrationInput input = Orbit(1024, 1.0, 4);
  const FocalPair& p = input.pairs[2];  // 36 degrees apart
  const Eigen::Vector2d c(512, 384);
  const double truth = 0.9 * 1024;
  const double at_truth =
      EssentialFitScore(p.F, p.x1, p.x2, truth, c, truth, c, 2);
  for (double factor : {0.7, 0.85, 1.2, 1.5}) {
    const double f = factor * truth;
    EXPECT_GT(EssentialFitScore(p.F, p.x1, p.x2, f, c, f, c, 2), at_truth)
        << factor;
  }
}

}  // namespace
}  // namespace vantage
