// The reference step the Schur solvers are tested against: it must solve
// the damped normal equations, which is checked here without its matrix,
// through products with each observation's Jacobian blocks.
#include "ba/native/reference_step.h"

#include <gtest/gtest.h>

#include <Eigen/Core>
#include <vector>

#include "ba/native/native_problem.h"
#include "ba/native/observation_jacobian.h"
#include "ba/native/thread_pool.h"
#include "ba/problem/ba_layout.h"
#include "datasets/synthetic_scene.h"

namespace vantage::internal {
namespace {

// The gradient of the damped model m(d) = |J d + r|^2 / 2 + d^T D d / 2,
// J^T (J d + r) + D d, over (reduced coordinates, then 3 per point).
Eigen::VectorXd ModelGradient(const NativeProblem& p, const Eigen::VectorXd& d,
                              const std::vector<double>& dc,
                              const std::vector<double>& dp) {
  const int nc = p.reduced_size();
  Eigen::VectorXd out = Eigen::VectorXd::Zero(d.size());
  for (const NativeObservation& o : p.observations()) {
    const double* v = p.values(o);
    const Eigen::Map<const Mat23> jp(PointJacobian(v, o));
    Eigen::Vector2d u = CameraJacobianTimes(p, o, d.data()) +
                        Eigen::Map<const Eigen::Vector2d>(v);
    if (o.point_variable) u += jp * d.segment<3>(nc + 3 * o.point);
    for (int s = 0; s < 2; ++s) {
      if (o.block[s] < 0) continue;
      const ReducedBlock& b = p.blocks()[o.block[s]];
      const double* jac = SlotJacobian(v, o, s);
      for (int c = 0; c < b.size; ++c) {
        out[b.offset + c] += jac[c] * u[0] + jac[b.size + c] * u[1];
      }
    }
    if (o.point_variable)
      out.segment<3>(nc + 3 * o.point) += jp.transpose() * u;
  }
  for (int i = 0; i < nc; ++i) out[i] += dc[i] * d[i];
  for (size_t i = 0; i < dp.size(); ++i) out[nc + i] += dp[i] * d[nc + i];
  return out;
}

TEST(NativeReferenceStep, ZeroesTheDampedModelsGradient) {
  // Pinhole cameras with their focal lengths refined, one pose held and
  // the scale fixed: held coordinates in pose and intrinsics blocks.
  SyntheticSceneOptions o;
  o.num_cameras = 6;
  o.num_points = 300;
  o.model = CameraModelId::kPinhole;
  o.noise_px = 0.5;
  o.outlier_fraction = 0.05;
  o.pose_perturbation = 3e-3;
  o.point_perturbation = 3e-2;
  SyntheticScene scene = SynthesizeScene(o);
  BundleAdjustmentConfig config;
  config.gauge = GaugeFixing::kFirstImageAndScale;
  BundleAdjustmentOptions options;
  options.refine_intrinsics = IntrinsicsRefinement::kFocal;
  BaLayout layout(config, options, &scene.initial);
  NativeProblem problem(&layout, options.loss, options.loss_scale);
  ThreadPool pool(1);
  double cost = 0;
  ASSERT_TRUE(
      problem.Evaluate(problem.cameras(), problem.points(), true, pool, &cost));
  // A damping as LM would use it.
  std::vector<double> dc(problem.reduced_size(), 1e-2);
  std::vector<double> dp(3 * problem.num_points(), 1e-3);

  const std::optional<Eigen::VectorXd> d = ReferenceStep(problem, dc, dp);
  ASSERT_TRUE(d.has_value());
  ASSERT_EQ(d->size(), problem.reduced_size() + 3 * problem.num_points());
  const Eigen::VectorXd zero = Eigen::VectorXd::Zero(d->size());
  const double g0 = ModelGradient(problem, zero, dc, dp).norm();  // |J^T r|
  ASSERT_GT(g0, 0);
  EXPECT_LT(ModelGradient(problem, *d, dc, dp).norm() / g0, 1e-9);
  int held = 0;
  for (const ReducedBlock& b : problem.blocks()) {
    for (int c : b.held) {
      EXPECT_EQ((*d)[b.offset + c], 0.0);
      ++held;
    }
  }
  EXPECT_GT(held, 0) << "no held coordinate: the test lost its point";
}

}  // namespace
}  // namespace vantage::internal
