// The bundle adjustment diagnosis: every symptom fires on a synthetic
// problem built to show it, and none fires on a clean one.
#include <gtest/gtest.h>

#include <iostream>

#include "ba/bundle_adjustment.h"
#include "datasets/synthetic_scene.h"

namespace vantage {
namespace {

SyntheticSceneOptions CleanOptions() {
  SyntheticSceneOptions o;
  o.num_cameras = 12;
  o.num_points = 1500;
  o.noise_px = 0.5;
  o.pose_perturbation = 2e-3;
  o.point_perturbation = 2e-2;
  o.seed = 4;
  return o;
}

// The first two poses held at the truth: holding one translation
// coordinate for the scale (kFirstImageAndScale) leaves the far end of a
// 12-camera street uncertain to 20% of its length, which is a true
// symptom, but not the one the other tests are about.
BundleAdjustmentConfig AnchorGauge(SyntheticScene* scene) {
  BundleAdjustmentConfig c;
  auto it = scene->initial.mutable_images().begin();
  for (int i = 0; i < 2; ++i, ++it) {
    it->second.pose = scene->truth.image(it->first).pose;
    c.constant_poses.insert(it->first);
  }
  return c;
}

// Runs the adjustment and returns the names of the symptoms that fired,
// printing the whole table (the test log then shows the measures).
std::set<std::string> Fired(SyntheticScene* scene,
                            const BundleAdjustmentOptions& options) {
  const BundleAdjustmentConfig config = AnchorGauge(scene);
  const BundleAdjustmentSummary s =
      AdjustBundle(config, options, &scene->initial);
  EXPECT_TRUE(s.usable);
  EXPECT_FALSE(s.diagnosis.empty());
  std::set<std::string> fired;
  for (const BaSymptom& d : s.diagnosis) {
    std::cout << (d.present ? "FIRES " : "ok    ") << d.name << ": "
              << d.measured << "\n";
    if (d.present) {
      fired.insert(d.name);
      EXPECT_FALSE(d.cause.empty());
      EXPECT_FALSE(d.fix.empty());
    }
  }
  return fired;
}

// Intrinsics held: with a focal length and distortion free per camera
// (BAL), a camera's distance along its axis trades against its focal
// length, and its position is uncertain whatever the scene.
BundleAdjustmentOptions Options() {
  BundleAdjustmentOptions o;
  o.compute_covariance = true;
  o.refine_intrinsics = IntrinsicsRefinement::kNone;
  return o;
}

TEST(BaDiagnosis, SilentOnACleanProblem) {
  for (BaBackend backend : {BaBackend::kNative, BaBackend::kCeres}) {
    SyntheticScene scene = SynthesizeScene(CleanOptions());
    BundleAdjustmentOptions options = Options();
    options.backend = backend;
    EXPECT_EQ(Fired(&scene, options), std::set<std::string>{})
        << ToString(backend);
  }
}

TEST(BaDiagnosis, OutliersDominating) {
  SyntheticSceneOptions o = CleanOptions();
  o.outlier_fraction = 0.03;
  o.outlier_min_px = 30;
  SyntheticScene scene = SynthesizeScene(o);
  BundleAdjustmentOptions options = Options();
  options.loss = LossType::kSquared;
  EXPECT_EQ(Fired(&scene, options).count("outliers"), 1u);
}

TEST(BaDiagnosis, LossScaleBelowTheNoise) {
  SyntheticSceneOptions o = CleanOptions();
  o.noise_px = 2.0;  // Huber bends at 1 px, inside the noise
  SyntheticScene scene = SynthesizeScene(o);
  EXPECT_EQ(Fired(&scene, Options()).count("loss-scale"), 1u);
}

TEST(BaDiagnosis, PoorlyTriangulatedPointsAndLargeUncertainty) {
  SyntheticSceneOptions o = CleanOptions();
  o.min_depth =
      2000;  // 1-unit baselines: angles of a few hundredths of a degree
  o.max_depth = 3000;
  o.point_perturbation = 1;
  SyntheticScene scene = SynthesizeScene(o);
  const std::set<std::string> fired = Fired(&scene, Options());
  EXPECT_EQ(fired.count("poorly-triangulated-points"), 1u);
  EXPECT_EQ(fired.count("large-uncertainty"), 1u);
}

TEST(BaDiagnosis, PoorlyObservedCamera) {
  SyntheticScene scene = SynthesizeScene(CleanOptions());
  // The last image keeps 5 of its observations (10 residuals for its 9
  // parameters), all near one spot.
  Image& last = scene.initial.mutable_images().rbegin()->second;
  const Eigen::Vector2d spot = last.observations.front().xy;
  std::vector<std::pair<double, size_t>> by_distance;
  for (size_t k = 0; k < last.observations.size(); ++k) {
    if (!last.observations[k].HasPoint3D()) continue;
    by_distance.emplace_back((last.observations[k].xy - spot).norm(), k);
  }
  std::sort(by_distance.begin(), by_distance.end());
  for (size_t n = 5; n < by_distance.size(); ++n) {
    scene.initial.DeleteTrackElement(last.image_id, by_distance[n].second);
  }
  // BAL cameras with their focal length and distortion free: those of the
  // last camera are unobserved by 5 points near one spot.
  BundleAdjustmentOptions options = Options();
  options.refine_intrinsics = IntrinsicsRefinement::kAll;
  EXPECT_EQ(Fired(&scene, options).count("poorly-observed-cameras"), 1u);
}

TEST(BaDiagnosis, DenseSolveOnASparseStructure) {
  SyntheticSceneOptions o = CleanOptions();
  o.num_cameras =
      60;  // a long row of cameras: each sees its neighbours' points
  o.num_points = 3000;
  SyntheticScene scene = SynthesizeScene(o);
  BundleAdjustmentOptions options;
  options.linear_solver = LinearSolver::kDenseSchur;
  options.max_iterations = 5;
  EXPECT_EQ(Fired(&scene, options).count("slow-solve"), 1u);
  SyntheticScene again = SynthesizeScene(o);
  options.linear_solver = LinearSolver::kSparseSchur;
  EXPECT_EQ(Fired(&again, options).count("slow-solve"), 0u);
}

TEST(BaDiagnosis, DivergenceOrOscillation) {
  SyntheticSceneOptions o = CleanOptions();
  o.pose_perturbation = 0.3;  // rotations off by ~17 degrees
  o.point_perturbation = 3;
  SyntheticScene scene = SynthesizeScene(o);
  BundleAdjustmentOptions options;
  options.loss = LossType::kSquared;
  EXPECT_EQ(Fired(&scene, options).count("divergence-or-oscillation"), 1u);
}

}  // namespace
}  // namespace vantage
