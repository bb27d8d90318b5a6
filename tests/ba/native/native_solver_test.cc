// The native Levenberg-Marquardt: the Schur solve against the full sparse
// Cholesky solve of the same damped system (ReferenceStep), the
// trust-region branches, the robust cost and the covariance against the
// Ceres backend.
#include <gtest/gtest.h>

#include <Eigen/Core>
#include <optional>

#include "ba/bundle_adjustment.h"
#include "ba/native/native_problem.h"
#include "ba/native/reduced_solver.h"
#include "ba/native/reference_step.h"
#include "ba/native/schur_system.h"
#include "ba/native/thread_pool.h"
#include "ba/native/trust_region.h"
#include "ba/problem/ba_layout.h"
#include "datasets/synthetic_scene.h"

namespace vantage::internal {
namespace {

SyntheticScene MakeScene(double noise, double outliers, CameraModelId model,
                         uint32_t seed = 5) {
  SyntheticSceneOptions o;
  o.num_cameras = 8;
  o.num_points = 400;
  o.model = model;
  o.noise_px = noise;
  o.outlier_fraction = outliers;
  o.outlier_min_px = 30;
  o.pose_perturbation = 3e-3;
  o.point_perturbation = 3e-2;
  o.seed = seed;
  return SynthesizeScene(o);
}

// Puts every image of `scene` on one shared camera, so that observations
// touch two reduced blocks (pose and shared intrinsics).
// The images taking turns on `count` cameras (copies of the first).
Reconstruction ShareCameras(const Reconstruction& in, int count) {
  Reconstruction out;
  std::vector<CameraId> cams;
  for (int c = 0; c < count; ++c) {
    cams.push_back(out.AddCamera(in.cameras().begin()->second));
  }
  for (const auto& [id, p] : in.points()) {
    Point3D copy = p;
    copy.track.clear();
    out.AddPoint(copy);
  }
  size_t next = 0;
  for (const auto& [id, image] : in.images()) {
    Image copy = image;
    copy.camera_id = cams[next++ % cams.size()];
    copy.observations.clear();
    const ImageId new_id = out.AddImage(copy);
    for (const Observation& obs : image.observations) {
      out.AddObservation(new_id, obs.xy, obs.point3d_id);
    }
  }
  return out;
}

Reconstruction ShareOneCamera(const Reconstruction& in) {
  return ShareCameras(in, 1);
}

// The same scene with its images (each on its own camera) added in a
// scrambled order, every 7th along the line: cameras that share points are
// no longer neighbours in S, whose pattern is then not a band, so its
// Cholesky factor fills blocks outside the pattern.
Reconstruction ScrambleImageOrder(const Reconstruction& in) {
  Reconstruction out;
  for (const auto& [id, p] : in.points()) {
    Point3D copy = p;
    copy.track.clear();
    out.AddPoint(copy);
  }
  std::vector<const Image*> images;
  for (const auto& [id, image] : in.images()) images.push_back(&image);
  EXPECT_NE(images.size() % 7, 0u);  // so that i -> 7 i is a permutation
  for (size_t i = 0; i < images.size(); ++i) {
    const Image& image = *images[(7 * i) % images.size()];
    // New ids in the new order (Add* keeps an id that is still free).
    Camera camera = in.cameras().at(image.camera_id);
    camera.camera_id = 0;
    Image copy = image;
    copy.image_id = 0;
    copy.camera_id = out.AddCamera(camera);
    copy.observations.clear();
    const ImageId new_id = out.AddImage(copy);
    for (const Observation& obs : image.observations) {
      out.AddObservation(new_id, obs.xy, obs.point3d_id);
    }
  }
  return out;
}

// A line of 24 BAL cameras with short tracks (at most 3 consecutive
// cameras), scrambled: S is sparse, not banded, and its factor fills
// blocks outside its pattern.
Reconstruction ScrambledLine() {
  SyntheticSceneOptions o;
  o.num_cameras = 24;
  o.num_points = 600;
  o.model = CameraModelId::kBal;
  o.max_observations_per_point = 3;
  o.mean_track_length = 2.5;
  o.noise_px = 0.5;
  o.pose_perturbation = 3e-3;
  o.point_perturbation = 3e-2;
  return ScrambleImageOrder(SynthesizeScene(o).initial);
}

void ExpectSchurEqualsFullCholesky(Reconstruction* rec,
                                   const BundleAdjustmentConfig& config,
                                   const BundleAdjustmentOptions& options,
                                   LinearSolver solver) {
  BaLayout layout(config, options, rec);
  NativeProblem problem(&layout, options.loss, options.loss_scale);
  SchurSystem system(&problem);
  ThreadPool pool(2);
  double cost = 0;
  ASSERT_TRUE(
      problem.Evaluate(problem.cameras(), problem.points(), true, pool, &cost));
  system.ComputeGradient(pool);
  // A damping as LM would use it, well above round-off: diag(H) / 1e3.
  std::vector<double> dc, dp(3 * problem.num_points());
  for (int i = 0; i < 3 * problem.num_points(); ++i) {
    dp[i] = system.point_diagonal()[i] * 1e-3 + 1e-9;
  }
  std::unique_ptr<ReducedSolver> reduced =
      solver == LinearSolver::kDenseSchur ? MakeDenseReducedSolver(system)
                                          : MakeSparseReducedSolver(system);
  ASSERT_TRUE(system.Eliminate(
      dp.data(),
      [&](const std::vector<double>& diag_u, double* d) {
        for (size_t i = 0; i < diag_u.size(); ++i)
          d[i] = diag_u[i] * 1e-3 + 1e-9;
        dc.assign(d, d + diag_u.size());
      },
      true, pool));
  std::vector<double> step_c(problem.reduced_size()), step_p(dp.size());
  int iterations = 0;
  ASSERT_TRUE(reduced->Solve(system, pool, step_c.data(), &iterations));
  // A solver is reused at every iteration: solving the same system again
  // must not see anything the first solve left behind (a factor in place).
  std::vector<double> again(step_c.size());
  ASSERT_TRUE(reduced->Solve(system, pool, again.data(), &iterations));
  EXPECT_EQ(again, step_c) << ToString(solver);
  system.BackSubstitute(step_c.data(), step_p.data(), pool);

  // The whole damped system, solved by sparse Cholesky without Schur.
  const std::optional<Eigen::VectorXd> reference =
      ReferenceStep(problem, dc, dp);
  ASSERT_TRUE(reference.has_value());
  const Eigen::VectorXd& full = *reference;
  Eigen::VectorXd schur(full.size());
  for (int i = 0; i < problem.reduced_size(); ++i) schur[i] = step_c[i];
  for (size_t i = 0; i < step_p.size(); ++i) {
    schur[problem.reduced_size() + i] = step_p[i];
  }
  ASSERT_GT(full.norm(), 1e-6);
  EXPECT_LT((schur - full).norm() / full.norm(), 1e-9) << ToString(solver);
}

TEST(NativeSchur, EqualsTheFullSparseCholeskySolve) {
  for (LinearSolver solver :
       {LinearSolver::kDenseSchur, LinearSolver::kSparseSchur}) {
    // BAL cameras: one 9-parameter block per image (fixed-size kernels),
    // Huber with outliers, gauge and scale held.
    SyntheticScene scene = MakeScene(0.5, 0.05, CameraModelId::kBal);
    BundleAdjustmentConfig config;
    config.gauge = GaugeFixing::kFirstImageAndScale;
    config.constant_points.insert(scene.initial.points().begin()->first);
    BundleAdjustmentOptions options;
    ExpectSchurEqualsFullCholesky(&scene.initial, config, options, solver);

    // One shared pinhole camera with its focal length refined: two blocks
    // per observation (the general kernels), one pose held.
    SyntheticScene shared = MakeScene(0.5, 0.0, CameraModelId::kPinhole);
    Reconstruction rec = ShareOneCamera(shared.initial);
    BundleAdjustmentConfig held;
    held.constant_poses.insert(rec.images().begin()->first);
    BundleAdjustmentOptions focal;
    focal.refine_intrinsics = IntrinsicsRefinement::kFocal;
    ExpectSchurEqualsFullCholesky(&rec, held, focal, solver);

    // Two cameras taking turns, focal length and distortion refined, one
    // point held: a point's observations share two intrinsics blocks
    // (their share of S summed per block, schur_former.cc), one point's
    // observations only their own.
    Reconstruction two = ShareCameras(shared.initial, 2);
    BundleAdjustmentConfig held_point = held;
    held_point.constant_points.insert(two.points().begin()->first);
    BundleAdjustmentOptions distortion;
    distortion.refine_intrinsics = IntrinsicsRefinement::kFocalAndDistortion;
    ExpectSchurEqualsFullCholesky(&two, held_point, distortion, solver);

    // A longer line of cameras with short tracks, scrambled: S is sparse,
    // not banded, and larger than one block of the dense Cholesky.
    Reconstruction scrambled = ScrambledLine();
    BundleAdjustmentConfig gauge;
    gauge.gauge = GaugeFixing::kFirstImageAndScale;
    ExpectSchurEqualsFullCholesky(&scrambled, gauge, options, solver);
  }
}

TEST(TrustRegion, AcceptRejectAndCeiling) {
  TrustRegion t;
  EXPECT_EQ(t.radius(), TrustRegion::kInitialRadius);
  // Accept: a perfect model (rho = 1) triples the radius, a poor one
  // (rho = 0.25) keeps 1 - 0.5^3 = 0.875 of... divides by it.
  t.Accept(1.0);
  EXPECT_DOUBLE_EQ(t.radius(), 3e4);
  t.Accept(0.25);
  EXPECT_DOUBLE_EQ(t.radius(), 3e4 / (1.0 - (-0.5) * (-0.5) * (-0.5)));
  for (int i = 0; i < 100; ++i) t.Accept(1.0);
  EXPECT_EQ(t.radius(), TrustRegion::kMaxRadius);  // lambda's floor
  // Reject: divided by 2, then 4, then 8 ...; an accepted step resets it.
  t.Reject();
  EXPECT_DOUBLE_EQ(t.radius(), TrustRegion::kMaxRadius / 2);
  t.Reject();
  EXPECT_DOUBLE_EQ(t.radius(), TrustRegion::kMaxRadius / 8);
  t.Accept(0.5);  // rho = 0.5: divided by max(1/3, 1 - 0) = 1
  EXPECT_DOUBLE_EQ(t.radius(), TrustRegion::kMaxRadius / 8);
  t.Reject();
  EXPECT_DOUBLE_EQ(t.radius(), TrustRegion::kMaxRadius / 16);
  // Ceiling: rejections drive lambda = 1 / radius to its ceiling.
  int rejections = 0;
  while (!t.at_ceiling()) t.Reject(), ++rejections;
  EXPECT_LE(t.radius(), TrustRegion::kMinRadius);
  EXPECT_GE(t.lambda(), 1.0 / TrustRegion::kMinRadius);
  EXPECT_LT(rejections, 20);  // the divisor doubles each time
}

// The LM run itself takes each branch: accepted steps grow the region by
// the rule above, rejected ones shrink it, and the cost never rises.
TEST(NativeLm, AcceptedAndRejectedStepsFollowTheRule) {
  SyntheticSceneOptions o;
  o.num_cameras = 8;
  o.num_points = 400;
  o.num_cameras = 12;
  o.num_points = 1500;
  o.pose_perturbation = 0.3;  // far enough that some steps fail
  o.point_perturbation = 3;
  o.noise_px = 0.5;
  o.seed = 4;
  SyntheticScene scene = SynthesizeScene(o);
  BundleAdjustmentConfig config;
  config.gauge = GaugeFixing::kFirstImageAndScale;
  BundleAdjustmentOptions options;
  options.loss = LossType::kSquared;
  options.max_iterations = 50;
  const BundleAdjustmentSummary s =
      AdjustBundle(config, options, &scene.initial);
  ASSERT_TRUE(s.usable);
  ASSERT_EQ(s.backend, "native");
  int accepted = 0, rejected = 0;
  double radius = TrustRegion::kInitialRadius, cost = s.initial_cost;
  for (const BaStep& step : s.steps) {
    EXPECT_LE(step.cost, cost);
    if (step.accepted) {
      ++accepted;
      EXPECT_GE(step.radius, radius / 3.0 * (1 - 1e-12));  // at most / 3
      EXPECT_LE(step.radius, 3.0 * radius * (1 + 1e-12));  // at most x 3
    } else {
      ++rejected;
      EXPECT_LE(step.radius, radius / 2 * (1 + 1e-12));
    }
    radius = step.radius;
    cost = step.cost;
  }
  EXPECT_GT(accepted, 0);
  EXPECT_GT(rejected, 0) << "no step was rejected: the test lost its point";
}

BundleAdjustmentOptions Backend(BaBackend backend, LossType loss) {
  BundleAdjustmentOptions o;
  o.backend = backend;
  o.loss = loss;
  o.loss_scale = 2.0;
  o.max_iterations = 100;
  o.function_tolerance = 1e-12;
  o.gradient_tolerance = 1e-12;
  o.parameter_tolerance = 1e-12;
  return o;
}

// Robust costs: Ceres' HuberLoss and CauchyLoss through its corrector, and
// ours, on a problem where 10% of the observations are gross outliers.
TEST(NativeLm, RobustCostsMatchCeres) {
  for (LossType loss : {LossType::kHuber, LossType::kCauchy}) {
    std::vector<double> initial, final;
    for (BaBackend backend : {BaBackend::kNative, BaBackend::kCeres}) {
      SyntheticScene scene = MakeScene(0.5, 0.10, CameraModelId::kBal);
      BundleAdjustmentConfig config;
      config.gauge = GaugeFixing::kFirstImageAndScale;
      const BundleAdjustmentSummary s =
          AdjustBundle(config, Backend(backend, loss), &scene.initial);
      ASSERT_TRUE(s.usable);
      initial.push_back(s.initial_cost);
      final.push_back(s.final_cost);
    }
    EXPECT_NEAR(initial[0] / initial[1], 1.0, 1e-12) << ToString(loss);
    EXPECT_NEAR(final[0] / final[1], 1.0, 1e-8) << ToString(loss);
    EXPECT_LT(final[0], initial[0]);
  }
}

// The same pose covariance from both backends, at the same point (no
// iteration, so both evaluate exactly the same parameters; the native
// backend then assembles S point by point, never having formed it).
TEST(NativeLm, CovarianceEqualsTheCeresBackend) {
  for (CameraModelId model : {CameraModelId::kBal, CameraModelId::kPinhole}) {
    std::vector<BundleAdjustmentSummary> out;
    for (BaBackend backend : {BaBackend::kNative, BaBackend::kCeres}) {
      SyntheticScene scene = MakeScene(0.5, 0.0, model);
      Reconstruction rec = model == CameraModelId::kPinhole
                               ? ShareOneCamera(scene.initial)
                               : scene.initial;
      BundleAdjustmentConfig config;
      config.gauge = GaugeFixing::kFirstImageAndScale;
      BundleAdjustmentOptions options = Backend(backend, LossType::kHuber);
      options.refine_intrinsics = IntrinsicsRefinement::kFocal;
      options.max_iterations = 0;
      options.compute_covariance = true;
      out.push_back(AdjustBundle(config, options, &rec));
      ASSERT_TRUE(out.back().usable);
    }
    EXPECT_NEAR(out[0].sigma2 / out[1].sigma2, 1.0, 1e-9);
    ASSERT_EQ(out[0].uncertainty.size(), out[1].uncertainty.size());
    for (const auto& [id, u] : out[1].uncertainty) {
      const PoseUncertainty& n = out[0].uncertainty.at(id);
      const double scale = u.pose_covariance.norm();
      if (scale == 0) {
        EXPECT_EQ(n.pose_covariance.norm(), 0) << "image " << id;
        continue;
      }
      EXPECT_LT((n.pose_covariance - u.pose_covariance).norm() / scale, 1e-7)
          << "image " << id;
      EXPECT_NEAR(n.position_std / u.position_std, 1.0, 1e-7);
    }
  }
}

// After iterations, the native backend takes S for the covariance from
// the solver's own formation (with no iteration, as above, it assembles S
// point by point): the same covariance as the Ceres backend evaluating the
// native solution, for each solver.
TEST(NativeLm, CovarianceFromTheFormedSchurComplementEqualsTheCeresBackend) {
  for (LinearSolver solver :
       {LinearSolver::kDenseSchur, LinearSolver::kSparseSchur,
        LinearSolver::kIterativeSchur}) {
    SyntheticScene scene = MakeScene(0.5, 0.0, CameraModelId::kPinhole);
    Reconstruction rec = ShareOneCamera(scene.initial);
    BundleAdjustmentConfig config;
    config.gauge = GaugeFixing::kFirstImageAndScale;
    BundleAdjustmentOptions options =
        Backend(BaBackend::kNative, LossType::kHuber);
    options.linear_solver = solver;
    options.refine_intrinsics = IntrinsicsRefinement::kFocal;
    options.max_iterations = 3;
    options.compute_covariance = true;
    const BundleAdjustmentSummary native = AdjustBundle(config, options, &rec);
    ASSERT_TRUE(native.usable);
    ASSERT_GT(native.iterations, 0);
    options = Backend(BaBackend::kCeres, LossType::kHuber);
    options.refine_intrinsics = IntrinsicsRefinement::kFocal;
    options.max_iterations = 0;
    options.compute_covariance = true;
    const BundleAdjustmentSummary ceres = AdjustBundle(config, options, &rec);
    ASSERT_TRUE(ceres.usable);
    EXPECT_NEAR(native.sigma2 / ceres.sigma2, 1.0, 1e-9) << ToString(solver);
    ASSERT_EQ(native.uncertainty.size(), ceres.uncertainty.size());
    for (const auto& [id, u] : ceres.uncertainty) {
      const PoseUncertainty& n = native.uncertainty.at(id);
      const double scale = u.pose_covariance.norm();
      if (scale == 0) {
        EXPECT_EQ(n.pose_covariance.norm(), 0) << "image " << id;
        continue;
      }
      EXPECT_LT((n.pose_covariance - u.pose_covariance).norm() / scale, 1e-7)
          << ToString(solver) << ", image " << id;
    }
  }
}

// Both backends reach the same minimum, with every Schur solver.
TEST(NativeLm, SchurSolversAgreeWithTheCeresBackend) {
  SyntheticScene reference = MakeScene(0.5, 0.02, CameraModelId::kBal);
  BundleAdjustmentConfig config;
  config.gauge = GaugeFixing::kFirstImageAndScale;
  const BundleAdjustmentSummary ceres = AdjustBundle(
      config, Backend(BaBackend::kCeres, LossType::kHuber), &reference.initial);
  for (LinearSolver solver :
       {LinearSolver::kDenseSchur, LinearSolver::kSparseSchur,
        LinearSolver::kIterativeSchur}) {
    SyntheticScene scene = MakeScene(0.5, 0.02, CameraModelId::kBal);
    BundleAdjustmentOptions options =
        Backend(BaBackend::kNative, LossType::kHuber);
    options.linear_solver = solver;
    const BundleAdjustmentSummary s =
        AdjustBundle(config, options, &scene.initial);
    ASSERT_TRUE(s.usable);
    EXPECT_EQ(s.linear_solver, ToString(solver));
    // PCG's inexact steps take another path to the same minimum.
    const double tolerance =
        solver == LinearSolver::kIterativeSchur ? 1e-4 : 1e-8;
    EXPECT_NEAR(s.final_cost / ceres.final_cost, 1.0, tolerance)
        << ToString(solver);
  }
}

// A whole LM run on a sparse S whose factor fills blocks outside S's
// pattern (the scrambled line of cameras): the dense solver must take the
// sparse one's steps. Every iteration refills S, and blocks outside the
// pattern must be zeros again, not the previous factor's fill (on
// Ladybug-49 that bug left the dense run 0.3% above the others).
TEST(NativeLm, DenseAndSparseSchurTakeTheSameStepsOnASparseProblem) {
  const Reconstruction scrambled = ScrambledLine();
  BundleAdjustmentConfig config;
  config.gauge = GaugeFixing::kFirstImageAndScale;
  std::vector<BundleAdjustmentSummary> runs;
  for (LinearSolver solver :
       {LinearSolver::kSparseSchur, LinearSolver::kDenseSchur}) {
    Reconstruction rec = scrambled;
    BundleAdjustmentOptions options =
        Backend(BaBackend::kNative, LossType::kHuber);
    options.linear_solver = solver;
    options.max_iterations = 20;
    runs.push_back(AdjustBundle(config, options, &rec));
    ASSERT_TRUE(runs.back().usable);
  }
  ASSERT_GT(runs[0].steps.size(), 3u);
  ASSERT_EQ(runs[0].steps.size(), runs[1].steps.size());
  for (size_t i = 0; i < runs[0].steps.size(); ++i) {
    EXPECT_NEAR(runs[1].steps[i].cost / runs[0].steps[i].cost, 1.0, 1e-9)
        << "iteration " << i;
  }
}

}  // namespace
}  // namespace vantage::internal
