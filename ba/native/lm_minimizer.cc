#include "ba/native/lm_minimizer.h"

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <cstring>

namespace vantage::internal {

namespace {

// Ceres' bounds on the scaled diagonal (min_lm_diagonal, max_lm_diagonal).
constexpr double kMinDiagonal = 1e-6;
constexpr double kMaxDiagonal = 1e32;
// Ceres' min_relative_decrease: a step is accepted above this gain ratio.
constexpr double kMinRelativeDecrease = 1e-3;
// Ceres' max_num_consecutive_invalid_steps.
constexpr int kMaxInvalidSteps = 5;

using Clock = std::chrono::steady_clock;

double Since(Clock::time_point start) {
  return std::chrono::duration<double>(Clock::now() - start).count();
}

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
  // Also V, gp per point and the largest |gp| (the cameras' part of the
  // gradient follows in Eliminate).
  bool EvaluateWithJacobians(double* cost, double* gradient_max);
  double Damping(double h, double s) const;  // D / radius, unscaled
  // Damps and eliminates the points; false if a point block fails.
  bool Eliminate();
  // Solves for the step after Eliminate; false if the linear algebra failed.
  bool Solve(int* linear_iterations);
  double StepNormAndCandidate();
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
  Clock::time_point start_;
};

bool Minimizer::EvaluateWithJacobians(double* cost, double* gradient_max) {
  const auto t = Clock::now();
  const bool ok = problem_.Evaluate(
      problem_.cameras(), problem_.points(), /*jacobians=*/true, pool_, cost,
      [this](int chunk) { system_.ComputePointGradient(chunk); });
  *gradient_max = system_.PointGradientMax();
  result_.jacobian_seconds += Since(t);
  return ok;
}

double Minimizer::Damping(double h, double s) const {
  const double scaled = std::clamp(s * s * h, kMinDiagonal, kMaxDiagonal);
  return scaled / (s * s * region_.radius());
}

bool Minimizer::Eliminate() {
  const auto t = Clock::now();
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
  result_.linear_solver_seconds += Since(t);
  return ok;
}

bool Minimizer::Solve(int* linear_iterations) {
  const auto t = Clock::now();
  const bool ok =
      solver_.Solve(system_, pool_, step_c_.data(), linear_iterations);
  if (ok) {
    model_change_ =
        system_.BackSubstitute(step_c_.data(), step_p_.data(), pool_);
  }
  result_.linear_solver_seconds += Since(t);
  return ok;
}

// Writes x + step into the candidate buffers; returns |step|.
double Minimizer::StepNormAndCandidate() {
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

LmResult Minimizer::Run() {
  start_ = Clock::now();
  double cost = 0;
  double gradient_max = 0;  // points' part until Eliminate adds the cameras'
  if (!EvaluateWithJacobians(&cost, &gradient_max)) {
    result_.message = "residual and Jacobian evaluation failed at the start";
    result_.total_seconds = Since(start_);
    return result_;
  }
  result_.initial_cost = result_.final_cost = cost;
  result_.usable = true;
  bool gradient_complete = false;  // the cameras' part follows Eliminate
  for (size_t i = 0; i < scale_p_.size(); ++i) {
    scale_p_[i] = 1.0 / (1.0 + std::sqrt(system_.point_diagonal()[i]));
  }
  LmIteration it0;
  it0.cost = cost;
  it0.gradient_max_norm = gradient_max;
  it0.radius = region_.radius();
  it0.accepted = true;
  it0.seconds = Since(start_);
  result_.trace.push_back(it0);
  Print(it0);

  // Ceres sets |x| only after the first accepted step (so the parameter
  // tolerance cannot stop the first iteration).
  double x_norm = -1;
  int invalid_steps = 0;
  bool last_accepted = true;
  for (;;) {
    if (region_.at_ceiling()) {
      result_.termination = "CONVERGENCE";
      result_.message = "minimum trust region radius reached";
      break;
    }
    if (result_.iterations >= options_.max_iterations) {
      result_.termination = "NO_CONVERGENCE";
      result_.message = "maximum number of iterations reached";
      break;
    }
    bool valid = Eliminate();
    if (valid && !gradient_complete) {
      gradient_max = std::max(gradient_max, system_.camera_gradient_max());
      gradient_complete = true;
      result_.trace.back().gradient_max_norm = gradient_max;
      // Ceres checks the gradient after every accepted step (and at 0).
      if (last_accepted && gradient_max <= options_.gradient_tolerance) {
        result_.termination = "CONVERGENCE";
        result_.message = "gradient tolerance reached";
        break;
      }
    }
    ++result_.iterations;
    LmIteration it;
    it.iteration = result_.iterations;
    it.gradient_max_norm = gradient_max;
    valid = valid && Solve(&it.linear_iterations);
    const double model_change = valid ? model_change_ : 0.0;
    valid = valid && model_change > 0.0 && std::isfinite(model_change);
    if (!valid) {
      // Ceres: an invalid step shrinks the region like a rejected one.
      it.valid = false;
      if (++invalid_steps >= kMaxInvalidSteps) {
        result_.termination = "FAILURE";
        result_.message = "too many consecutive invalid steps";
        it.cost = cost;
        it.radius = region_.radius();
        it.seconds = Since(start_);
        result_.trace.push_back(it);
        Print(it);
        break;
      }
      region_.Reject();
      it.cost = cost;
      it.radius = region_.radius();
      it.seconds = Since(start_);
      result_.trace.push_back(it);
      Print(it);
      last_accepted = false;
      continue;
    }
    invalid_steps = 0;

    it.step_norm = StepNormAndCandidate();
    double candidate_cost = 0;
    const auto t = Clock::now();
    if (!problem_.Evaluate(candidate_cameras_.data(), candidate_points_.data(),
                           /*jacobians=*/false, pool_, &candidate_cost)) {
      candidate_cost = std::numeric_limits<double>::max();
    }
    result_.residual_seconds += Since(t);

    // Converged: as Ceres, the candidate is not taken and the iteration
    // is not counted.
    if (it.step_norm <= options_.parameter_tolerance *
                            (x_norm + options_.parameter_tolerance)) {
      result_.termination = "CONVERGENCE";
      result_.message = "parameter tolerance reached";
      --result_.iterations;
      break;
    }
    it.cost_change = cost - candidate_cost;
    if (std::abs(it.cost_change) <= options_.function_tolerance * cost) {
      result_.termination = "CONVERGENCE";
      result_.message = "function tolerance reached";
      --result_.iterations;
      break;
    }
    it.relative_decrease = it.cost_change / model_change;
    if (it.relative_decrease > kMinRelativeDecrease) {
      std::memcpy(problem_.cameras(), candidate_cameras_.data(),
                  candidate_cameras_.size() * sizeof(double));
      std::memcpy(problem_.points(), candidate_points_.data(),
                  candidate_points_.size() * sizeof(double));
      x_norm = VariableNorm();
      if (!EvaluateWithJacobians(&cost, &gradient_max)) {
        result_.termination = "FAILURE";
        result_.message = "residual and Jacobian evaluation failed";
        result_.usable = false;
        break;
      }
      gradient_complete = false;
      region_.Accept(it.relative_decrease);
      ++result_.successful_iterations;
      it.accepted = true;
      last_accepted = true;
    } else {
      region_.Reject();
      last_accepted = false;
    }
    it.cost = cost;
    it.radius = region_.radius();
    it.seconds = Since(start_);
    result_.trace.push_back(it);
    Print(it);
  }
  result_.final_cost = cost;
  result_.total_seconds = Since(start_);
  return result_;
}

}  // namespace

LmResult MinimizeLm(NativeProblem& problem, SchurSystem& system,
                    ReducedSolver& solver, ThreadPool& pool,
                    const LmOptions& options) {
  Minimizer m(problem, system, solver, pool, options);
  return m.Run();
}

}  // namespace vantage::internal
