// Measures the two matcher backends and the two USAC variants on full-size
// fountain-P11 pairs (8192 features per image), the figures behind the
// defaults in matcher.h and two_view_verification.h. Extraction at full
// size takes about a minute, so it runs only when asked:
//   VANTAGE_MATCH_BENCHMARK=1 features_tests --gtest_filter='MatchBench*'
// Wall times are the best of three runs (other work on the machine only
// adds time); CPU time is the process's, summed over threads.
#include <gtest/gtest.h>

#include <algorithm>
#include <chrono>
#include <cstdio>
#include <cstdlib>
#include <ctime>
#include <fstream>
#include <string>

#include "features/geometry/relative_pose_refinement.h"
#include "features/geometry/two_view_verification.h"
#include "features/matching/matcher.h"
#include "tests/support/strecha_data.h"

namespace vantage {
namespace {

using testing_data::StrechaPose;

const std::vector<std::pair<int, int>> kPairs = {{0, 1}, {1, 2}, {2, 3},
                                                 {4, 5}, {0, 2}, {3, 5}};

double WallNow() {
  return std::chrono::duration<double>(
             std::chrono::steady_clock::now().time_since_epoch())
      .count();
}

double CpuNow() {
  timespec t;
  clock_gettime(CLOCK_PROCESS_CPUTIME_ID, &t);
  return t.tv_sec + 1e-9 * t.tv_nsec;
}

std::string LoadAverage() {
  std::ifstream in("/proc/loadavg");
  std::string one;
  in >> one;
  return one;
}

struct Pair {
  int i, j;
  Eigen::Matrix3d R;  // ground truth, x_j = R x_i + t
  Eigen::Vector3d t;
};

// Matches whose Sampson distance to the ground-truth epipolar geometry is
// under 4 px: a count of correct matches that does not depend on RANSAC.
int CorrectMatches(const Pair& pair, const ImageFeatures& a,
                   const ImageFeatures& b, const Camera& camera,
                   const std::vector<FeatureMatch>& matches) {
  const Eigen::Matrix3d e = EssentialFromPose(pair.R, pair.t);
  const std::vector<double>& k = camera.params;
  auto normalised = [&](const Keypoint& p) {
    return Eigen::Vector2d((p.x - k[2]) / k[0], (p.y - k[3]) / k[1]);
  };
  int correct = 0;
  for (const FeatureMatch& m : matches) {
    correct += SampsonDistance(e, normalised(a.keypoints[m.idx1]),
                               normalised(b.keypoints[m.idx2])) *
                   k[0] <
               4.0;
  }
  return correct;
}

TEST(MatchBenchmark, BackendsAndUsacVariantsOnFullSizeFountain) {
  if (std::getenv("VANTAGE_MATCH_BENCHMARK") == nullptr) {
    GTEST_SKIP() << "benchmark: set VANTAGE_MATCH_BENCHMARK=1 to run it";
  }
  if (!testing_data::HaveStrecha("fountain-P11")) {
    GTEST_SKIP() << "fountain-P11 not found under " VANTAGE_SHARED_DATASETS;
  }
  std::printf("load average at start: %s\n", LoadAverage().c_str());
  const auto features = testing_data::StrechaFeatures(
      "fountain-P11", {0, 1, 2, 3, 4, 5}, 3200, 8192);
  const Camera camera = testing_data::StrechaCamera("fountain-P11");
  std::vector<Pair> pairs;
  for (const auto& [i, j] : kPairs) {
    Pair p{i, j, {}, {}};
    testing_data::GroundTruthRelativePose(StrechaPose("fountain-P11", i),
                                          StrechaPose("fountain-P11", j), &p.R,
                                          &p.t);
    pairs.push_back(p);
  }

  struct Config {
    const char* name;
    MatcherBackend backend;
    int checks;
  };
  const Config configs[] = {{"brute-force", MatcherBackend::kBruteForce, 0},
                            {"flann-32", MatcherBackend::kFlann, 32},
                            {"flann-64", MatcherBackend::kFlann, 64},
                            {"flann-128", MatcherBackend::kFlann, 128}};
  std::vector<std::vector<FeatureMatch>> exact(pairs.size());
  std::printf("%-12s %7s %8s %8s %8s %8s %8s %8s %8s\n", "matcher", "threads",
              "prep_s", "wall_s", "cpu_s", "matches", "correct", "inliers",
              "rot_err");
  for (const Config& config : configs) {
    MatchOptions options;
    options.backend = config.backend;
    if (config.checks > 0) options.flann_checks = config.checks;
    double start = WallNow();
    std::vector<std::unique_ptr<PreparedDescriptors>> prepared;
    for (const ImageFeatures* f : features) {
      prepared.push_back(PrepareDescriptors(f->descriptors, options));
    }
    const double prepare = (WallNow() - start) / features.size();
    for (int threads : {1, 2}) {
      options.num_threads = threads;
      double wall = 0, cpu = 0, max_rotation_error = 0;
      int matches = 0, correct = 0, inliers = 0;
      for (size_t k = 0; k < pairs.size(); ++k) {
        const Pair& p = pairs[k];
        std::vector<FeatureMatch> m;
        double best = 1e9;
        const double cpu_start = CpuNow();
        for (int repeat = 0; repeat < 3; ++repeat) {
          start = WallNow();
          m = MatchDescriptors(*prepared[p.i], *prepared[p.j], options);
          best = std::min(best, WallNow() - start);
        }
        cpu += (CpuNow() - cpu_start) / 3;
        wall += best;
        if (config.backend == MatcherBackend::kBruteForce) {
          if (threads == 1) exact[k] = m;
          EXPECT_EQ(m, exact[k]) << "brute force depends on threads";
        }
        matches += m.size();
        correct += CorrectMatches(p, *features[p.i], *features[p.j], camera, m);
        const TwoViewGeometry g =
            VerifyPair(features[p.i]->keypoints, features[p.j]->keypoints, m,
                       &camera, &camera, VerificationOptions());
        inliers += g.num_inliers_E;
        const double error =
            testing_data::RotationAngleDeg(g.R.transpose() * p.R);
        max_rotation_error = std::max(max_rotation_error, error);
        EXPECT_LT(error, 0.5) << config.name << " " << p.i << "-" << p.j;
      }
      const double n = pairs.size();
      std::printf("%-12s %7d %8.3f %8.3f %8.3f %8.0f %8.0f %8.0f %8.3f\n",
                  config.name, threads, prepare, wall / n, cpu / n, matches / n,
                  correct / n, inliers / n, max_rotation_error);
    }
  }

  std::printf("\n%-10s %8s %8s %8s %8s\n", "usac", "wall_s", "inliers",
              "rot_med", "rot_max");
  for (RobustMethod method : {RobustMethod::kMagsac, RobustMethod::kAccurate}) {
    VerificationOptions options;
    options.method = method;
    double wall = 0;
    int inliers = 0;
    std::vector<double> errors;
    for (size_t k = 0; k < pairs.size(); ++k) {
      const Pair& p = pairs[k];
      double best = 1e9;
      TwoViewGeometry g;
      for (int repeat = 0; repeat < 3; ++repeat) {
        const double start = WallNow();
        g = VerifyPair(features[p.i]->keypoints, features[p.j]->keypoints,
                       exact[k], &camera, &camera, options);
        best = std::min(best, WallNow() - start);
      }
      wall += best;
      inliers += g.num_inliers_E;
      errors.push_back(testing_data::RotationAngleDeg(g.R.transpose() * p.R));
    }
    std::sort(errors.begin(), errors.end());
    std::printf("%-10s %8.3f %8.0f %8.3f %8.3f\n",
                method == RobustMethod::kMagsac ? "magsac" : "accurate",
                wall / pairs.size(), double(inliers) / pairs.size(),
                errors[errors.size() / 2], errors.back());
  }
  std::printf("load average at end: %s\n", LoadAverage().c_str());
}

}  // namespace
}  // namespace vantage
