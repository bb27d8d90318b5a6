// The textbook trilateration example, solved through the same
// Levenberg-Marquardt setup as bundle adjustment: beacons (0,0), (10,0),
// (0,10), measured ranges 5.2, 8.0, 6.9, start (5,5). The textbook rounds
// its intermediates to four decimals, hence the 5e-4 tolerance on iterates.
#include <ceres/ceres.h>
#include <gtest/gtest.h>

#include <Eigen/Dense>

#include "ba/ceres/lm_solver_options.h"

namespace vantage {
namespace {

struct RangeResidual {
  double bx, by, range;
  template <typename T>
  bool operator()(const T* x, T* r) const {
    const T dx = x[0] - T(bx), dy = x[1] - T(by);
    r[0] = ceres::sqrt(dx * dx + dy * dy) - T(range);
    return true;
  }
};

class IterateRecorder : public ceres::IterationCallback {
 public:
  explicit IterateRecorder(const double* x) : x_(x) {}
  ceres::CallbackReturnType operator()(
      const ceres::IterationSummary&) override {
    iterates.emplace_back(x_[0], x_[1]);
    return ceres::SOLVER_CONTINUE;
  }
  std::vector<Eigen::Vector2d> iterates;

 private:
  const double* x_;
};

void BuildProblem(double* x, ceres::Problem* problem,
                  ceres::LossFunction* loss) {
  const double beacons[3][2] = {{0, 0}, {10, 0}, {0, 10}};
  const double ranges[3] = {5.2, 8.0, 6.9};
  for (int i = 0; i < 3; ++i) {
    problem->AddResidualBlock(
        new ceres::AutoDiffCostFunction<RangeResidual, 1, 2>(
            new RangeResidual{beacons[i][0], beacons[i][1], ranges[i]}),
        loss, x);
  }
}

TEST(Trilateration, NormalMatrixAtStart) {
  double x[2] = {5, 5};
  ceres::Problem problem;
  BuildProblem(x, &problem, nullptr);
  ceres::CRSMatrix crs;
  problem.Evaluate(ceres::Problem::EvaluateOptions(), nullptr, nullptr, nullptr,
                   &crs);
  Eigen::Matrix<double, 3, 2> j = Eigen::Matrix<double, 3, 2>::Zero();
  for (int r = 0; r < crs.num_rows; ++r) {
    for (int k = crs.rows[r]; k < crs.rows[r + 1]; ++k) {
      j(r, crs.cols[k]) = crs.values[k];
    }
  }
  const Eigen::Matrix2d jtj = j.transpose() * j;
  EXPECT_NEAR(jtj(0, 0), 1.5, 1e-12);
  EXPECT_NEAR(jtj(0, 1), -0.5, 1e-12);
  EXPECT_NEAR(jtj(1, 0), -0.5, 1e-12);
  EXPECT_NEAR(jtj(1, 1), 1.5, 1e-12);
}

TEST(Trilateration, GaussNewtonStepsThroughLevenbergMarquardt) {
  double x[2] = {5, 5};
  ceres::Problem problem;
  BuildProblem(x, &problem, nullptr);

  BundleAdjustmentOptions ba_options;
  ba_options.max_iterations = 2;
  ba_options.num_threads = 1;
  ceres::Solver::Options options = MakeLmSolverOptions(ba_options);
  options.linear_solver_type = ceres::DENSE_QR;
  // A vanishing LM damping (huge trust region) makes the step Gauss-Newton.
  options.initial_trust_region_radius = 1e16;
  options.function_tolerance = 0;
  options.gradient_tolerance = 0;
  options.parameter_tolerance = 0;
  options.update_state_every_iteration = true;
  IterateRecorder recorder(x);
  options.callbacks.push_back(&recorder);
  ceres::Solver::Summary summary;
  ceres::Solve(options, &problem, &summary);

  // iterates[0] is the start, then one entry per iteration.
  ASSERT_GE(recorder.iterates.size(), 3u) << summary.FullReport();
  const Eigen::Vector2d first_step =
      recorder.iterates[1] - Eigen::Vector2d(5, 5);
  EXPECT_NEAR(first_step.x(), -1.7123, 5e-4);
  EXPECT_NEAR(first_step.y(), -0.9343, 5e-4);
  EXPECT_NEAR(recorder.iterates[2].x(), 3.2070, 5e-4);
  EXPECT_NEAR(recorder.iterates[2].y(), 4.0199, 5e-4);
  EXPECT_EQ(summary.num_unsuccessful_steps, 0);
}

TEST(Trilateration, HuberWeight) {
  // Ceres' loss takes the squared residual s; rho'(s) is the IRLS weight.
  ceres::HuberLoss huber(1.0);
  double rho[3];
  huber.Evaluate(4.0 * 4.0, rho);
  EXPECT_DOUBLE_EQ(rho[1], 0.25);
  huber.Evaluate(0.5 * 0.5, rho);  // inside the quadratic zone: weight 1
  EXPECT_DOUBLE_EQ(rho[1], 1.0);
}

}  // namespace
}  // namespace vantage
