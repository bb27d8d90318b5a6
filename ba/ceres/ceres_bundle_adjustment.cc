#include "ba/ceres/ceres_bundle_adjustment.h"

#include <ceres/iteration_callback.h>
#include <ceres/solver.h>

#include <algorithm>
#include <cmath>

#include "ba/ceres/ceres_pose_covariance.h"
#include "ba/ceres/ceres_problem.h"
#include "ba/ceres/lm_solver_options.h"
#include "ba/ceres/reprojection_cache.h"
#include "pipeline/base/error.h"
#include "pipeline/base/stopwatch.h"

namespace vantage::internal {

namespace {

// Records (time, cost) and the step after every iteration, for
// cost-against-time plots and the diagnosis.
class CostTrace : public ceres::IterationCallback {
 public:
  explicit CostTrace(BundleAdjustmentSummary* out) : out_(out) {}
  ceres::CallbackReturnType operator()(
      const ceres::IterationSummary& it) override {
    // A rejected step reports the rejected candidate's cost; the state
    // (and so the trace) keeps the last accepted one.
    auto& trace = out_->cost_trace;
    const double cost =
        it.step_is_successful || trace.empty() ? it.cost : trace.back().second;
    trace.emplace_back(it.cumulative_time_in_seconds, cost);
    if (it.iteration > 0) {
      BaStep s;
      s.iteration = it.iteration;
      s.cost = cost;
      s.accepted = it.step_is_successful;
      s.valid = it.step_is_valid;
      s.radius = it.trust_region_radius;
      s.linear_iterations = it.linear_solver_iterations;
      out_->steps.push_back(s);
    }
    return ceres::SOLVER_CONTINUE;
  }

 private:
  BundleAdjustmentSummary* out_;
};

void SetLinearSolver(LinearSolver solver, CeresProblem& ba,
                     const BundleAdjustmentOptions& ba_options,
                     ceres::Solver::Options* options) {
  options->sparse_linear_algebra_library_type = ceres::SUITE_SPARSE;
  switch (solver) {
    case LinearSolver::kAuto:  // resolved before
    case LinearSolver::kSparseSchur:
      options->linear_solver_type = ceres::SPARSE_SCHUR;
      break;
    case LinearSolver::kDenseSchur:
      options->linear_solver_type = ceres::DENSE_SCHUR;
      break;
    case LinearSolver::kIterativeSchur:
      options->linear_solver_type = ceres::ITERATIVE_SCHUR;
      options->preconditioner_type = ceres::SCHUR_JACOBI;
      // With few cameras the reduced camera system is small: forming it
      // once per LM step costs about what one implicit product pass over
      // the Jacobian does, and then every CG iteration is a small dense
      // product (Dubrovnik-16: 0.06 s per LM iteration against 0.09-0.10
      // implicit). With many, the implicit form saves its memory.
      options->use_explicit_schur_complement =
          ba.num_variable_pose_blocks() <=
          ba_options.auto_dense_schur_max_cameras;
      break;
    case LinearSolver::kSparseCholesky:
      // No elimination ordering: the whole normal equations are factored.
      options->linear_solver_type = ceres::SPARSE_NORMAL_CHOLESKY;
      return;
  }
  options->linear_solver_ordering = ba.SchurOrdering();
}

// Plain (non-robust) RMS reprojection error over the problem's pixel
// residuals (with priors, the reprojection blocks only).
double RmsError(CeresProblem& ba) {
  ceres::Problem& problem = ba.problem();
  const int num_observations = ba.num_observations();
  if (num_observations == 0) return 0;
  ceres::Problem::EvaluateOptions eval;
  eval.residual_blocks = ba.reprojection_blocks();
  eval.apply_loss_function = false;
  eval.num_threads = kCeresThreads;
  double cost = 0;
  problem.Evaluate(eval, &cost, nullptr, nullptr, nullptr);
  return std::sqrt(2.0 * cost / num_observations);
}

}  // namespace

void AdjustBundleCeres(const BundleAdjustmentOptions& options,
                       LinearSolver solver, BaLayout* layout,
                       BundleAdjustmentSummary* out, bool* hit_min_radius,
                       const std::map<Point3DId, PointPrior>* priors) {
  const Stopwatch setup_start;
  CeresProblem ba(options, layout, priors);
  ceres::Problem& ceres_problem = ba.problem();
  out->num_parameters = ceres_problem.NumParameters();
  ceres::Solver::Options solver_options = MakeLmSolverOptions(options);
  SetLinearSolver(solver, ba, options, &solver_options);
  CostTrace trace(out);
  solver_options.callbacks.push_back(&trace);
  out->initial_rms_px = RmsError(ba);
  out->setup_seconds += setup_start.Seconds();

  std::string why;
  if (!solver_options.IsValid(&why)) {
    throw InputError("bundle adjustment: invalid solver options: " + why);
  }
  ceres::Solver::Summary summary;
  ceres::Solve(solver_options, &ceres_problem, &summary);

  // Ceres counts the evaluation at the start as a successful iteration 0.
  out->iterations = std::max<int>(0, summary.iterations.size() - 1);
  out->successful_iterations = std::max(0, summary.num_successful_steps - 1);
  out->initial_cost = summary.initial_cost;
  out->final_cost = summary.final_cost;
  out->termination = ceres::TerminationTypeToString(summary.termination_type);
  out->usable = summary.IsSolutionUsable();
  out->jacobian_seconds = summary.jacobian_evaluation_time_in_seconds;
  out->residual_seconds = summary.residual_evaluation_time_in_seconds;
  out->linear_solver_seconds = summary.linear_solver_time_in_seconds;
  out->total_seconds = summary.total_time_in_seconds;
  out->final_rms_px = RmsError(ba);
  *hit_min_radius =
      summary.message.find("Minimum trust region radius") != std::string::npos;

  if (options.compute_covariance && out->usable) {
    const Stopwatch start;
    PoseCovarianceResult cov = EstimatePoseCovariance(ba);
    out->sigma2 = cov.sigma2;
    out->uncertainty = std::move(cov.per_image);
    out->covariance_seconds = start.Seconds();
  }
}

}  // namespace vantage::internal
