#include "ba/native/lm_minimizer.h"
#include "pipeline/base/stopwatch.h"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <cstring>
#include <limits>
#include <optional>

namespace vantage::internal {

namespace {

// Ceres' bounds on the scaled diagonal (min_lm_diagonal, max_lm_diagonal).
constexpr double kMinDiagonal = 1e-6;
constexpr double kMaxDiagonal = 1e32;
// Ceres' min_relative_decrease: a step is accepted above this gain ratio.
constexpr double kMinRelativeDecrease = 1e-3;
// Ceres' max_num_consecutive_invalid_steps.
constexpr int kMaxInvalidSteps = 5;

// Why the loop ended, in Ceres' words.
struct Stop {
  const char* termination;  // CONVERGENCE, NO_CONVERGENCE or FAILURE
  const char* message;
  bool usable = true;  // the kept state is a solution
};

class Minimizer {
 public:
  Minimizer(NativeProblem& problem, SchurSystem& system, ReducedSolver& solver,
            ThreadPool& pool, const LmOptions& options)
      : problem_(problem),
        system_(system),
        solver_(solver),
        pool_(pool),
        options_(options) {
    const int nc = problem_.reduced_size();
    const int np = 3 * problem_.num_points();
    scale_c_.assign(nc, 1.0), scale_p_.assign(np, 1.0);
    dc_.assign(nc, 0.0), dp_.assign(np, 0.0);
    step_c_.assign(nc, 0.0), step_p_.assign(np, 0.0);
    candidate_cameras_.assign(
        problem_.cameras(), problem_.cameras() + problem_.num_camera_params());
    candidate_points_.assign(problem_.points(), problem_.points() + np);
  }

  LmResult Run();

 private:
  // The steps of an iteration, in the order Run takes them.
  // Cost, Jacobians, V and gp per point and the largest |gp| at the kept
  // state (the cameras' part of the gradient follows in Eliminate).
  bool EvaluateJacobians();
  void StartAtIterationZero();
  // Damps and eliminates the points; false if a point block fails.
  bool Eliminate();
  // Once per evaluation, after its first elimination: the cameras' part of
  // the gradient.
  void CompleteGradient();
  LmIteration NewIteration() const;
  // The step and its model decrease, if the linear algebra gave a usable
  // one (a positive, finite decrease).
  std::optional<double> SolveStep(int* linear_iterations);
  // Writes x + step into the candidate buffers; returns |step|.
  double MakeCandidate();
  double EvaluateCandidate();
  // Makes the candidate the kept state and evaluates the Jacobians there;
  // false if that evaluation failed.
  bool TakeCandidate();
  // The one place an iteration enters the trace (and is printed).
  void Record(LmIteration it);
  LmResult Finish(const Stop& stop);

  // The stopping rules, Ceres' own, in the order Run checks them.
  std::optional<Stop> MinRadiusReached() const;
  std::optional<Stop> MaxIterationsReached() const;
  std::optional<Stop> GradientToleranceReached() const;
  std::optional<Stop> TooManyInvalidSteps() const;
  std::optional<Stop> ParameterToleranceReached(double step_norm) const;
  std::optional<Stop> FunctionToleranceReached(double cost_change) const;

  double Damping(double h, double s) const;  // D / radius, unscaled
  double VariableNorm() const;
  void Print(const LmIteration& it) const;

  NativeProblem& problem_;
  SchurSystem& system_;
  ReducedSolver& solver_;
  ThreadPool& pool_;
  const LmOptions& options_;
  std::vector<double> scale_c_, scale_p_;  // Jacobi scaling, iteration 0
  std::vector<double> dc_, dp_;            // damping D / radius
  std::vector<double> step_c_, step_p_;
  std::vector<double> candidate_cameras_, candidate_points_;
  bool camera_scale_set_ = false;
  double model_change_ = 0;  // of the last step solved
  TrustRegion region_;
  LmResult result_;
  Stopwatch start_;

  // The kept state.
  double cost_ = 0;
  double gradient_max_ = 0;         // max |g|; the points' part until
  bool gradient_complete_ = false;  // CompleteGradient adds the cameras'
  // |x|, known after the first accepted step (Ceres' rule: the parameter
  // tolerance cannot stop the first iteration).
  std::optional<double> x_norm_;
  bool last_accepted_ = true;  // iteration 0 counts as an accepted step
  int invalid_steps_ = 0;      // consecutive
};

// Ceres' trust-region loop (trust_region_minimizer.cc), one check or step
// per line: an iteration eliminates the points, solves for the step,
// evaluates the candidate and accepts or rejects it.
LmResult Minimizer::Run() {
  start_.Restart();
  if (!EvaluateJacobians()) {
    return Finish({"FAILURE",
                   "residual and Jacobian evaluation failed at the start",
                   /*usable=*/false});
  }
  StartAtIterationZero();
  for (;;) {
    if (auto stop = MinRadiusReached()) return Finish(*stop);
    if (auto stop = MaxIterationsReached()) return Finish(*stop);
    const bool eliminated = Eliminate();
    if (eliminated && !gradient_complete_) {
      CompleteGradient();
      if (auto stop = GradientToleranceReached()) return Finish(*stop);
    }
    LmIteration it = NewIteration();
    const std::optional<double> model_change =
        eliminated ? SolveStep(&it.linear_iterations) : std::nullopt;
    if (!model_change) {
      // Ceres: an invalid step shrinks the region like a rejected one.
      it.valid = false;
      ++invalid_steps_;
      if (auto stop = TooManyInvalidSteps()) {
        Record(it);
        return Finish(*stop);
      }
      region_.Reject();
      last_accepted_ = false;
      Record(it);
      continue;
    }
    invalid_steps_ = 0;

    it.step_norm = MakeCandidate();
    const double candidate_cost = EvaluateCandidate();
    // Converged: as Ceres, the candidate is not taken and the iteration is
    // neither counted nor recorded.
    if (auto stop = ParameterToleranceReached(it.step_norm)) {
      return Finish(*stop);
    }
    it.cost_change = cost_ - candidate_cost;
    if (auto stop = FunctionToleranceReached(it.cost_change)) {
      return Finish(*stop);
    }
    it.relative_decrease = it.cost_change / *model_change;
    it.accepted = it.relative_decrease > kMinRelativeDecrease;
    if (it.accepted) {
      if (!TakeCandidate()) {
        // Counted, but not recorded: no evaluated state to record.
        result_.iterations = it.iteration;
        return Finish({"FAILURE", "residual and Jacobian evaluation failed",
                       /*usable=*/false});
      }
      region_.Accept(it.relative_decrease);
      ++result_.successful_iterations;
    } else {
      region_.Reject();
    }
    last_accepted_ = it.accepted;
    Record(it);
  }
}

bool Minimizer::EvaluateJacobians() {
  const Stopwatch t;
  const bool ok = problem_.Evaluate(
      problem_.cameras(), problem_.points(), /*jacobians=*/true, pool_, &cost_,
      [this](int chunk) { system_.ComputePointGradient(chunk); });
  gradient_max_ = system_.PointGradientMax();
  gradient_complete_ = false;
  result_.jacobian_seconds += t.Seconds();
  return ok;
}

void Minimizer::StartAtIterationZero() {
  result_.initial_cost = cost_;
  for (size_t i = 0; i < scale_p_.size(); ++i) {
    scale_p_[i] = 1.0 / (1.0 + std::sqrt(system_.point_diagonal()[i]));
  }
  LmIteration it0;
  it0.gradient_max_norm = gradient_max_;
  it0.accepted = true;
  Record(it0);
}

bool Minimizer::Eliminate() {
  const Stopwatch t;
  const auto& diag_p = system_.point_diagonal();
  for (size_t i = 0; i < dp_.size(); ++i)
    dp_[i] = Damping(diag_p[i], scale_p_[i]);
  const bool ok = system_.Eliminate(
      dp_.data(),
      [this](const std::vector<double>& diag_u, double* dc) {
        if (!camera_scale_set_) {
          // Jacobi scaling from iteration 0, as Ceres: 1 / (1 + |column|).
          for (size_t i = 0; i < scale_c_.size(); ++i) {
            scale_c_[i] = 1.0 / (1.0 + std::sqrt(diag_u[i]));
          }
          camera_scale_set_ = true;
        }
        for (size_t i = 0; i < diag_u.size(); ++i) {
          dc[i] = Damping(diag_u[i], scale_c_[i]);
        }
      },
      solver_.needs_formed_s(), pool_);
  result_.linear_solver_seconds += t.Seconds();
  return ok;
}

void Minimizer::CompleteGradient() {
  gradient_max_ = std::max(gradient_max_, system_.camera_gradient_max());
  gradient_complete_ = true;
  // The record of the iteration that evaluated this state gets the whole
  // gradient (its printed line showed the points' part).
  result_.trace.back().gradient_max_norm = gradient_max_;
}

LmIteration Minimizer::NewIteration() const {
  LmIteration it;
  it.iteration = result_.iterations + 1;
  it.gradient_max_norm = gradient_max_;
  return it;
}

std::optional<double> Minimizer::SolveStep(int* linear_iterations) {
  const Stopwatch t;
  const bool ok =
      solver_.Solve(system_, pool_, step_c_.data(), linear_iterations);
  if (ok) {
    model_change_ =
        system_.BackSubstitute(step_c_.data(), step_p_.data(), pool_);
  }
  result_.linear_solver_seconds += t.Seconds();
  if (!ok || !(model_change_ > 0.0) || !std::isfinite(model_change_)) {
    return std::nullopt;
  }
  return model_change_;
}

double Minimizer::MakeCandidate() {
  double norm2 = 0;
  const double* x = problem_.cameras();
  for (const ReducedBlock& b : problem_.blocks()) {
    for (int c = 0; c < b.size; ++c) {
      const double d = step_c_[b.offset + c];
      candidate_cameras_[b.param_offset + c] = x[b.param_offset + c] + d;
      norm2 += d * d;
    }
  }
  const double* p = problem_.points();
  for (int i = 0; i < problem_.num_points(); ++i) {
    if (!problem_.point_variable(i)) continue;
    for (int c = 0; c < 3; ++c) {
      const double d = step_p_[3 * i + c];
      candidate_points_[3 * i + c] = p[3 * i + c] + d;
      norm2 += d * d;
    }
  }
  return std::sqrt(norm2);
}

double Minimizer::EvaluateCandidate() {
  double cost = 0;
  const Stopwatch t;
  if (!problem_.Evaluate(candidate_cameras_.data(), candidate_points_.data(),
                         /*jacobians=*/false, pool_, &cost)) {
    cost = std::numeric_limits<double>::max();  // rejected below
  }
  result_.residual_seconds += t.Seconds();
  return cost;
}

bool Minimizer::TakeCandidate() {
  std::memcpy(problem_.cameras(), candidate_cameras_.data(),
              candidate_cameras_.size() * sizeof(double));
  std::memcpy(problem_.points(), candidate_points_.data(),
              candidate_points_.size() * sizeof(double));
  x_norm_ = VariableNorm();
  return EvaluateJacobians();
}

void Minimizer::Record(LmIteration it) {
  it.cost = cost_;
  it.radius = region_.radius();
  it.seconds = start_.Seconds();
  result_.iterations = it.iteration;
  result_.trace.push_back(it);
  Print(it);
}

LmResult Minimizer::Finish(const Stop& stop) {
  result_.termination = stop.termination;
  result_.message = stop.message;
  result_.usable = stop.usable;
  result_.hit_min_radius = region_.at_ceiling();
  result_.final_cost = cost_;
  result_.total_seconds = start_.Seconds();
  return result_;
}

std::optional<Stop> Minimizer::MinRadiusReached() const {
  if (!region_.at_ceiling()) return std::nullopt;
  return Stop{"CONVERGENCE", "minimum trust region radius reached"};
}

std::optional<Stop> Minimizer::MaxIterationsReached() const {
  if (result_.iterations < options_.max_iterations) return std::nullopt;
  return Stop{"NO_CONVERGENCE", "maximum number of iterations reached"};
}

// Ceres checks the gradient after every accepted step (and at 0).
std::optional<Stop> Minimizer::GradientToleranceReached() const {
  if (!(last_accepted_ && gradient_max_ <= options_.gradient_tolerance)) {
    return std::nullopt;
  }
  return Stop{"CONVERGENCE", "gradient tolerance reached"};
}

std::optional<Stop> Minimizer::TooManyInvalidSteps() const {
  if (invalid_steps_ < kMaxInvalidSteps) return std::nullopt;
  return Stop{"FAILURE", "too many consecutive invalid steps"};
}

// |step| <= tol (|x| + tol). Before the first accepted step Ceres has no
// |x| and puts -1 in its place, so the bound tol (tol - 1) stops no step
// for any tolerance below 1; so does this.
std::optional<Stop> Minimizer::ParameterToleranceReached(
    double step_norm) const {
  const double tol = options_.parameter_tolerance;
  if (!(step_norm <= tol * (x_norm_.value_or(-1.0) + tol))) {
    return std::nullopt;
  }
  return Stop{"CONVERGENCE", "parameter tolerance reached"};
}

std::optional<Stop> Minimizer::FunctionToleranceReached(
    double cost_change) const {
  if (!(std::abs(cost_change) <= options_.function_tolerance * cost_)) {
    return std::nullopt;
  }
  return Stop{"CONVERGENCE", "function tolerance reached"};
}

double Minimizer::Damping(double h, double s) const {
  const double scaled = std::clamp(s * s * h, kMinDiagonal, kMaxDiagonal);
  return scaled / (s * s * region_.radius());
}

double Minimizer::VariableNorm() const {
  double norm2 = 0;
  const double* x = problem_.cameras();
  for (const ReducedBlock& b : problem_.blocks()) {
    for (int c = 0; c < b.size; ++c) {
      norm2 += x[b.param_offset + c] * x[b.param_offset + c];
    }
  }
  const double* p = problem_.points();
  for (int i = 0; i < problem_.num_points(); ++i) {
    if (!problem_.point_variable(i)) continue;
    for (int c = 0; c < 3; ++c) norm2 += p[3 * i + c] * p[3 * i + c];
  }
  return std::sqrt(norm2);
}

void Minimizer::Print(const LmIteration& it) const {
  if (!options_.print_progress) return;
  std::printf(
      "% 4d: cost %.6e  change % .3e  |g| %.2e  |step| %.2e  ratio % .2e  "
      "radius %.2e  lin_iter %d  %s  %.3f s\n",
      it.iteration, it.cost, it.cost_change, it.gradient_max_norm, it.step_norm,
      it.relative_decrease, it.radius, it.linear_iterations,
      it.accepted ? "accepted" : (it.valid ? "rejected" : "invalid"),
      it.seconds);
}

}  // namespace

LmResult MinimizeLm(NativeProblem& problem, SchurSystem& system,
                    ReducedSolver& solver, ThreadPool& pool,
                    const LmOptions& options) {
  Minimizer m(problem, system, solver, pool, options);
  return m.Run();
}

}  // namespace vantage::internal
