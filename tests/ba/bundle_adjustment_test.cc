// Bundle adjustment on synthetic scenes with known truth.
#include "ba/bundle_adjustment.h"

#include <gtest/gtest.h>

#include <set>

#include "datasets/synthetic_scene.h"
#include "pipeline/base/error.h"

namespace vantage {
namespace {

// Largest difference of any pose parameter from the truth.
double MaxPoseError(const Reconstruction& a, const Reconstruction& truth) {
  double worst = 0;
  for (const auto& [id, image] : a.images()) {
    const Pose& p = image.pose;
    const Pose& q = truth.image(id).pose;
    for (int i = 0; i < 6; ++i) {
      worst = std::max(worst, std::abs(p.params[i] - q.params[i]));
    }
  }
  return worst;
}

// Mean distance between estimated and true camera centres.
double MeanCenterError(const Reconstruction& a, const Reconstruction& truth) {
  double sum = 0;
  for (const auto& [id, image] : a.images()) {
    sum += (image.pose.Center() - truth.image(id).pose.Center()).norm();
  }
  return sum / a.images().size();
}

// Start the first two images at the truth so that the fixed gauge is the
// truth's frame and poses can be compared directly.
void AnchorGauge(const Reconstruction& truth, Reconstruction* initial) {
  auto it = initial->mutable_images().begin();
  for (int i = 0; i < 2; ++i, ++it) {
    it->second.pose = truth.image(it->first).pose;
  }
}

SyntheticScene MakeScene(double noise, double outliers, uint32_t seed = 3) {
  SyntheticSceneOptions o;
  o.num_cameras = 12;
  o.num_points = 1500;
  o.noise_px = noise;
  o.outlier_fraction = outliers;
  o.outlier_min_px = 30;
  o.pose_perturbation = 2e-3;
  o.point_perturbation = 2e-2;
  o.seed = seed;
  SyntheticScene scene = SynthesizeScene(o);
  AnchorGauge(scene.truth, &scene.initial);
  return scene;
}

BundleAdjustmentOptions TightOptions() {
  BundleAdjustmentOptions o;
  o.refine_intrinsics = IntrinsicsRefinement::kNone;
  o.max_iterations = 200;
  o.function_tolerance = 1e-16;
  o.gradient_tolerance = 1e-16;
  o.parameter_tolerance = 1e-16;
  return o;
}

BundleAdjustmentConfig GaugeFixed() {
  BundleAdjustmentConfig c;
  c.gauge = GaugeFixing::kFirstImageAndScale;
  return c;
}

TEST(BundleAdjustment, NoiseFreeSceneConvergesToTruth) {
  for (LinearSolver solver :
       {LinearSolver::kDenseSchur, LinearSolver::kSparseSchur,
        LinearSolver::kIterativeSchur, LinearSolver::kSparseCholesky}) {
    SyntheticScene scene = MakeScene(0.0, 0.0);
    ASSERT_GT(MaxPoseError(scene.initial, scene.truth), 1e-4);
    BundleAdjustmentOptions options = TightOptions();
    options.linear_solver = solver;
    const BundleAdjustmentSummary s =
        AdjustBundle(GaugeFixed(), options, &scene.initial);
    EXPECT_TRUE(s.usable) << ToString(solver);
    EXPECT_LT(MaxPoseError(scene.initial, scene.truth), 1e-6)
        << ToString(solver);
    EXPECT_LT(s.final_rms_px, 1e-6) << ToString(solver);
  }
}

TEST(BundleAdjustment, HuberRejectsGrossOutliersWhereSquaresDoNot) {
  const double noise = 0.5;
  // Reference: the error that the pixel noise alone leaves.
  SyntheticScene clean = MakeScene(noise, 0.0);
  AdjustBundle(GaugeFixed(), TightOptions(), &clean.initial);
  const double noise_level = MeanCenterError(clean.initial, clean.truth);

  SyntheticScene robust = MakeScene(noise, 0.10);
  BundleAdjustmentOptions huber = TightOptions();
  huber.loss = LossType::kHuber;
  huber.loss_scale = 1.0;
  AdjustBundle(GaugeFixed(), huber, &robust.initial);
  const double huber_error = MeanCenterError(robust.initial, robust.truth);

  SyntheticScene plain = MakeScene(noise, 0.10);
  BundleAdjustmentOptions squares = TightOptions();
  squares.loss = LossType::kSquared;
  AdjustBundle(GaugeFixed(), squares, &plain.initial);
  const double squares_error = MeanCenterError(plain.initial, plain.truth);

  RecordProperty("noise_level", std::to_string(noise_level));
  RecordProperty("huber_error", std::to_string(huber_error));
  RecordProperty("squares_error", std::to_string(squares_error));
  std::cout << "centre error: noise only " << noise_level << ", Huber "
            << huber_error << ", squares " << squares_error << "\n";
  EXPECT_LT(huber_error, 2.0 * noise_level);
  EXPECT_GT(squares_error, 5.0 * huber_error);
}

TEST(BundleAdjustment, SchurSolversAgreeOnFinalCost) {
  std::vector<double> costs;
  for (LinearSolver solver :
       {LinearSolver::kDenseSchur, LinearSolver::kSparseSchur,
        LinearSolver::kIterativeSchur}) {
    SyntheticScene scene = MakeScene(0.5, 0.02);
    BundleAdjustmentOptions options = TightOptions();
    options.linear_solver = solver;
    options.refine_intrinsics = IntrinsicsRefinement::kAll;
    const BundleAdjustmentSummary s =
        AdjustBundle(GaugeFixed(), options, &scene.initial);
    ASSERT_TRUE(s.usable);
    EXPECT_EQ(s.linear_solver, ToString(solver));
    costs.push_back(s.final_cost);
  }
  for (double c : costs) {
    EXPECT_NEAR(c / costs[0], 1.0, 1e-6);
  }
}

// Share of S's blocks that are nonzero, as the diagnosis measures it.
double SFill(const BundleAdjustmentSummary& s) {
  for (const BaSymptom& symptom : s.diagnosis) {
    if (symptom.name == "slow-solve") return symptom.value;
  }
  ADD_FAILURE() << "no slow-solve measure in the diagnosis";
  return -1;
}

// Above 50 cameras `auto` takes the dense solver when S is at least 30%
// full (every image sees much of one object) and the sparse one when it is
// banded (a street); the dense one reaches the sparse one's minimum.
TEST(BundleAdjustment, AutoSolverFollowsTheFillOfS) {
  struct Case {
    int cameras;
    double track_length;
    const char* expected;
  };
  for (const Case& c :
       {Case{60, 45, "dense-schur"}, Case{120, 4, "sparse-schur"}}) {
    SyntheticSceneOptions o;
    o.num_cameras = c.cameras;
    o.num_points = 40 * c.cameras;
    o.noise_px = 0.5;
    o.mean_track_length = c.track_length;
    o.max_observations_per_point = c.cameras;
    o.pose_perturbation = 2e-3;
    o.point_perturbation = 2e-2;
    o.seed = 7;
    const SyntheticScene scene = SynthesizeScene(o);
    std::vector<double> costs;
    for (LinearSolver solver :
         {LinearSolver::kAuto, LinearSolver::kSparseSchur}) {
      Reconstruction rec = scene.initial;
      AnchorGauge(scene.truth, &rec);
      BundleAdjustmentOptions options = TightOptions();
      options.max_iterations = 30;
      options.linear_solver = solver;
      const BundleAdjustmentSummary s =
          AdjustBundle(GaugeFixed(), options, &rec);
      ASSERT_TRUE(s.usable);
      if (solver == LinearSolver::kAuto) {
        EXPECT_EQ(s.linear_solver, c.expected)
            << c.cameras << " cameras, " << 100 * SFill(s) << "% of S";
        EXPECT_EQ(SFill(s) >= 0.30, std::string(c.expected) == "dense-schur");
      }
      costs.push_back(s.final_cost);
    }
    EXPECT_NEAR(costs[0] / costs[1], 1.0, 1e-6);
  }
}

// The residuals are evaluated on our threads, each into its own slot, and
// Ceres sums them on one thread: the thread count cannot change a bit.
TEST(BundleAdjustment, ThreadCountDoesNotChangeTheResult) {
  // Dense too: 12 cameras with intrinsics make S larger than one block of
  // the dense Cholesky, so its trailing update is split between threads.
  for (const LinearSolver solver :
       {LinearSolver::kSparseSchur, LinearSolver::kDenseSchur}) {
    std::vector<Reconstruction> results;
    std::vector<double> costs;
    for (int threads : {1, 2, 3}) {
      SyntheticScene scene = MakeScene(0.5, 0.02);
      BundleAdjustmentOptions options;
      options.linear_solver = solver;
      options.refine_intrinsics = IntrinsicsRefinement::kAll;
      options.num_threads = threads;
      const BundleAdjustmentSummary s =
          AdjustBundle(GaugeFixed(), options, &scene.initial);
      ASSERT_TRUE(s.usable);
      ASSERT_GT(s.iterations, 2);
      costs.push_back(s.final_cost);
      results.push_back(std::move(scene.initial));
    }
    for (size_t r = 1; r < results.size(); ++r) {
      EXPECT_EQ(costs[r], costs[0]);
      for (const auto& [id, image] : results[0].images()) {
        const Pose& other = results[r].image(id).pose;
        for (int i = 0; i < 6; ++i) {
          EXPECT_EQ(other.params[i], image.pose.params[i]) << "image " << id;
        }
      }
      for (const auto& [id, point] : results[0].points()) {
        EXPECT_EQ(results[r].point(id).xyz, point.xyz) << "point " << id;
      }
    }
  }
}

// With every pose and camera held the problem separates into one per
// point: AdjustPointsAlone must reach the joint solver's optimum (the same
// points, no higher cost) on a scene with noise and 5% gross outliers
// (the Huber loss at work), for BAL cameras at 1024 px and RADIAL ones at
// 4000 px, move nothing else, and give the same bits on one and two
// threads.
TEST(BundleAdjustment, PointsAloneReachTheJointOptimumWithEverythingElseHeld) {
  for (const bool large : {false, true}) {
    SyntheticSceneOptions o;
    o.num_cameras = 12;
    o.num_points = 1500;
    o.noise_px = 0.5;
    o.outlier_fraction = 0.05;
    o.outlier_min_px = 30;
    o.point_perturbation = 5e-2;
    o.seed = 9;
    if (large) {
      o.model = CameraModelId::kRadial;
      o.width = 4000;
      o.height = 3000;
      o.focal = 3200;
    }
    const SyntheticScene scene = SynthesizeScene(o);
    BundleAdjustmentOptions options = TightOptions();
    BundleAdjustmentConfig config;
    config.gauge = GaugeFixing::kNone;
    for (const auto& [id, image] : scene.initial.images()) {
      config.constant_poses.insert(id);
    }
    for (const auto& [id, camera] : scene.initial.cameras()) {
      config.constant_cameras.insert(id);
    }
    Reconstruction joint = scene.initial;
    const BundleAdjustmentSummary j = AdjustBundle(config, options, &joint);
    ASSERT_TRUE(j.usable);

    std::vector<Reconstruction> alone(2, scene.initial);
    std::vector<PointsAdjustmentSummary> summaries;
    for (int threads = 1; threads <= 2; ++threads) {
      options.num_threads = threads;
      summaries.push_back(AdjustPointsAlone(options, &alone[threads - 1]));
    }
    const PointsAdjustmentSummary& a = summaries[0];
    EXPECT_EQ(a.points, scene.initial.points().size());
    EXPECT_NEAR(a.initial_cost, j.initial_cost, 1e-9 * j.initial_cost);
    EXPECT_LE(a.final_cost, j.final_cost * (1 + 1e-9)) << "large " << large;
    EXPECT_LT(a.final_cost, 0.9 * a.initial_cost);
    // A point with a gross outlier among few views can have its robust
    // optimum far away or in several places (both solvers run off); the
    // others have one optimum, which both must find.
    std::set<Point3DId> with_outlier;
    size_t k = 0;
    for (const auto& [id, image] : scene.initial.images()) {
      for (const Observation& obs : image.observations) {
        if (scene.is_outlier[k++]) with_outlier.insert(obs.point3d_id);
      }
    }
    ASSERT_GT(with_outlier.size(), 50u);
    double worst = 0;
    for (const auto& [id, point] : joint.points()) {
      const Eigen::Vector3d& x = alone[0].point(id).xyz;
      EXPECT_EQ(alone[1].point(id).xyz, x) << "point " << id;
      if (with_outlier.count(id)) continue;
      worst = std::max(worst, (x - point.xyz).norm() / point.xyz.norm());
    }
    EXPECT_LT(worst, 1e-7) << "large " << large;
    for (const auto& [id, image] : alone[0].images()) {
      EXPECT_EQ(image.pose.params, scene.initial.image(id).pose.params);
    }
    for (const auto& [id, camera] : alone[0].cameras()) {
      EXPECT_EQ(camera.params, scene.initial.camera(id).params);
    }
  }
}

TEST(BundleAdjustment, ConstantPosesAndPointsStayPut) {
  SyntheticScene scene = MakeScene(0.5, 0.0);
  BundleAdjustmentConfig config;
  const ImageId held_image = scene.initial.images().rbegin()->first;
  const Point3DId held_point = scene.initial.points().begin()->first;
  config.constant_poses.insert(held_image);
  config.constant_points.insert(held_point);
  const Pose before = scene.initial.image(held_image).pose;
  const Eigen::Vector3d point_before = scene.initial.point(held_point).xyz;
  const std::vector<double> intrinsics_before =
      scene.initial.camera(scene.initial.image(held_image).camera_id).params;
  BundleAdjustmentOptions options = TightOptions();
  options.refine_intrinsics = IntrinsicsRefinement::kFocal;
  AdjustBundle(config, options, &scene.initial);
  EXPECT_EQ(scene.initial.image(held_image).pose.params, before.params);
  EXPECT_EQ(scene.initial.point(held_point).xyz, point_before);
  // Focal refined, distortion held.
  const auto& after =
      scene.initial.camera(scene.initial.image(held_image).camera_id).params;
  EXPECT_EQ(after[1], intrinsics_before[1]);
  EXPECT_EQ(after[2], intrinsics_before[2]);
}

TEST(BundleAdjustment, SharedIntrinsicsRecoverTheFocalLength) {
  SyntheticSceneOptions o;
  o.num_cameras = 10;
  o.num_points = 1500;
  o.model = CameraModelId::kPinhole;
  o.pose_perturbation = 1e-3;
  o.point_perturbation = 1e-2;
  SyntheticScene scene = SynthesizeScene(o);
  AnchorGauge(scene.truth, &scene.initial);
  // Put every image on one shared camera with a wrong focal length.
  Reconstruction shared;
  Camera camera = scene.truth.cameras().begin()->second;
  const double true_focal = camera.params[0];
  camera.params[0] *= 1.03;
  camera.params[1] *= 0.98;
  const CameraId cam = shared.AddCamera(camera);
  for (const auto& [id, p] : scene.initial.points()) {
    Point3D copy = p;
    shared.AddPoint(copy);
  }
  for (const auto& [id, image] : scene.initial.images()) {
    Image copy = image;
    copy.camera_id = cam;
    const ImageId new_id = shared.AddImage(copy);
    for (const Observation& obs : image.observations) {
      shared.AddObservation(new_id, obs.xy, obs.point3d_id);
    }
  }
  BundleAdjustmentOptions options = TightOptions();
  options.refine_intrinsics = IntrinsicsRefinement::kFocal;
  const BundleAdjustmentSummary s =
      AdjustBundle(GaugeFixed(), options, &shared);
  EXPECT_TRUE(s.usable);
  EXPECT_NEAR(shared.camera(cam).params[0], true_focal, 1e-6 * true_focal);
  EXPECT_NEAR(shared.camera(cam).params[1], true_focal, 1e-6 * true_focal);
  EXPECT_LT(s.final_rms_px, 1e-6);
}

TEST(BundleAdjustmentOptions, ParseAndCheck) {
  EXPECT_EQ(ParseLinearSolver("iterative-schur"),
            LinearSolver::kIterativeSchur);
  EXPECT_EQ(ParseLossType("cauchy"), LossType::kCauchy);
  EXPECT_THROW(ParseLinearSolver("qr"), InputError);
  BundleAdjustmentOptions o;
  EXPECT_EQ(o.Check(), "");
  o.loss_scale = -1;
  EXPECT_NE(o.Check(), "");
}

}  // namespace
}  // namespace vantage
