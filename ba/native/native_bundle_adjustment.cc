#include "ba/native/native_bundle_adjustment.h"

#include <cmath>
#include <numeric>

#include "ba/native/lm_minimizer.h"
#include "ba/native/native_covariance.h"
#include "ba/native/observation_jacobian.h"
#include "ba/native/schur_product.h"
#include "ba/problem/bundle_adjustment_options.h"
#include "pipeline/base/stopwatch.h"

namespace vantage::internal {

namespace {

// CG iterations an LM step typically takes with the block-Jacobi
// preconditioner on BAL problems (10-40): what forming S once is weighed
// against.
constexpr double kTypicalCgIterations = 20;

// PCG on the explicit S when forming it once costs less than the products
// it saves over a typical solve and it takes no more memory than the
// Jacobians: true for the few-camera, many-point problems of BAL; the
// implicit products for thousands of cameras with a dense camera graph.
bool UseExplicitS(const SchurSystem& system, const NativeProblem& problem) {
  // A product with the strips uses each stored value twice (block (j, k)
  // for y_j and, transposed, for y_k), a multiply and an add each.
  const double explicit_product = 4.0 * system.s_bytes() / sizeof(double);
  const double saved =
      kTypicalCgIterations * (ImplicitProductFlops(problem) - explicit_product);
  // The Jacobians' memory counted at BAL's size (the rule was set on BAL).
  const int64_t jacobian_bytes =
      sizeof(double) * static_cast<int64_t>(problem.num_observations()) *
      kBalObservationValues;
  return system.pattern().form_flops() <= saved &&
         system.s_bytes() <= jacobian_bytes;
}

// kAuto above the dense camera count: the dense solver when S is at least
// kDenseMinBlockFill full. Measured on bonsai (292 images round one
// object, 69% of the blocks, 1,755 columns): 0.12 s an iteration dense
// against 0.21 s sparse, the same costs. Only up to this many columns of S
// (500 images of 6 values): the dense solver holds 3 n^2 doubles (S, its
// factor, the LDLT fallback), 216 MB here, and its n^3/3 factorisation
// takes about a second.
constexpr int kDenseMaxColumns = 3000;

LinearSolver ByFill(const SchurSystem& system, const NativeProblem& problem) {
  return problem.reduced_size() <= kDenseMaxColumns &&
                 system.pattern().BlockFill() >= kDenseMinBlockFill
             ? LinearSolver::kDenseSchur
             : LinearSolver::kSparseSchur;
}

std::unique_ptr<ReducedSolver> MakeSolver(LinearSolver solver,
                                          const SchurSystem& system,
                                          const NativeProblem& problem) {
  switch (solver) {
    case LinearSolver::kDenseSchur:
      return MakeDenseReducedSolver(system);
    case LinearSolver::kIterativeSchur:
      return MakeIterativeReducedSolver(system, UseExplicitS(system, problem));
    default:
      return MakeSparseReducedSolver(system);
  }
}

double Rms(const std::vector<double>& squared) {
  if (squared.empty()) return 0;
  return std::sqrt(std::accumulate(squared.begin(), squared.end(), 0.0) /
                   squared.size());
}

BaStep StepOf(const LmIteration& it) {
  BaStep s;
  s.iteration = it.iteration;
  s.cost = it.cost;
  s.accepted = it.accepted;
  s.valid = it.valid;
  s.radius = it.radius;
  s.linear_iterations = it.linear_iterations;
  return s;
}

}  // namespace

NativeBundleAdjustment::NativeBundleAdjustment(
    const BundleAdjustmentOptions& options, LinearSolver solver,
    BaLayout* layout)
    : options_(options), solver_(solver), layout_(layout) {}

NativeBundleAdjustment::~NativeBundleAdjustment() = default;

void NativeBundleAdjustment::Solve(BundleAdjustmentSummary* summary) {
  const Stopwatch setup_start;
  pool_ = std::make_unique<ThreadPool>(options_.num_threads);
  problem_ = std::make_unique<NativeProblem>(layout_, options_.loss,
                                             options_.loss_scale);
  system_ = std::make_unique<SchurSystem>(problem_.get());
  if (solver_ == LinearSolver::kAuto) solver_ = ByFill(*system_, *problem_);
  reduced_ = MakeSolver(solver_, *system_, *problem_);
  summary->initial_rms_px = Rms(problem_->SquaredErrors(*pool_));
  summary->setup_seconds += setup_start.Seconds();

  LmOptions lm;
  lm.max_iterations = options_.max_iterations;
  lm.function_tolerance = options_.function_tolerance;
  lm.gradient_tolerance = options_.gradient_tolerance;
  lm.parameter_tolerance = options_.parameter_tolerance;
  lm.print_progress = options_.print_progress;
  const LmResult r = MinimizeLm(*problem_, *system_, *reduced_, *pool_, lm);
  hit_min_radius_ = r.hit_min_radius;

  summary->iterations = r.iterations;
  summary->successful_iterations = r.successful_iterations;
  summary->initial_cost = r.initial_cost;
  summary->final_cost = r.final_cost;
  summary->termination = r.termination;
  summary->usable = r.usable;
  summary->jacobian_seconds = r.jacobian_seconds;
  summary->residual_seconds = r.residual_seconds;
  summary->linear_solver_seconds = r.linear_solver_seconds;
  summary->total_seconds = r.total_seconds;
  // Every iteration after the 0th, as the summary keeps it.
  for (size_t i = 1; i < r.trace.size(); ++i) {
    summary->cost_trace.emplace_back(r.trace[i].seconds, r.trace[i].cost);
    summary->steps.push_back(StepOf(r.trace[i]));
  }
  if (!r.usable) return;
  summary->final_rms_px = Rms(problem_->SquaredErrors(*pool_));

  // The problem holds the Jacobians at the solution: the last evaluation
  // with Jacobians was of the last accepted state.
  if (options_.compute_covariance) {
    const Stopwatch start;
    PoseCovarianceResult cov = EstimateNativePoseCovariance(
        *layout_, *problem_, *system_, *pool_, r.final_cost);
    summary->sigma2 = cov.sigma2;
    summary->uncertainty = std::move(cov.per_image);
    summary->covariance_seconds = start.Seconds();
  }
}

}  // namespace vantage::internal
