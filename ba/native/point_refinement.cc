#include "ba/native/point_refinement.h"

#include <Eigen/Cholesky>
#include <Eigen/Core>
#include <algorithm>
#include <cmath>
#include <vector>

namespace vantage::internal {

namespace {

// Half the robust cost of the observations at `x` (as the BA reports it),
// and, when asked, the Gauss-Newton system of the loss-corrected
// residuals. False if some observation does not project.
bool Linearise(const std::vector<PointObservation>& obs,
               const Eigen::Vector3d& x, const RobustLoss& loss, double* cost,
               Eigen::Matrix3d* h, Eigen::Vector3d* g) {
  *cost = 0;
  if (h) h->setZero();
  if (g) g->setZero();
  for (const PointObservation& o : obs) {
    const double* blocks[3] = {o.pose, o.camera, x.data()};
    double residual[2];
    double jp[6];
    double* jacobians[3] = {nullptr, nullptr, h ? jp : nullptr};
    if (!EvaluateReprojectionBlocks(o.model, CostLayout::kSplit, *o.rotation,
                                    blocks, o.xy.data(), residual,
                                    h ? jacobians : nullptr)) {
      return false;
    }
    const int size = 3;
    double* corrected[1] = {h ? jp : nullptr};
    *cost += 0.5 * loss.Correct(residual, corrected, &size, 1);
    if (!h) continue;
    const Eigen::Map<const Eigen::Matrix<double, 2, 3, Eigen::RowMajor>> j(jp);
    const Eigen::Map<const Eigen::Vector2d> r(residual);
    h->noalias() += j.transpose() * j;
    g->noalias() += j.transpose() * r;
  }
  return true;
}

}  // namespace

// Levenberg-Marquardt on one point, with the native solver's damping rule
// (lambda diag(H), lambda /3 after a step taken, x2, x4, ... after one
// refused) and its stops: a relative cost decrease below the function
// tolerance, a step below the parameter tolerance relative to |x|, or the
// iteration limit.
PointRefinement RefinePoint(const std::vector<PointObservation>& obs,
                            const BundleAdjustmentOptions& options,
                            const RobustLoss& loss, Eigen::Vector3d* x) {
  PointRefinement out;
  double cost;
  Eigen::Matrix3d h;
  Eigen::Vector3d g;
  if (!Linearise(obs, *x, loss, &cost, &h, &g)) return out;
  out.initial_cost = cost;
  double lambda = 1e-4;
  double refused_factor = 2;
  int iteration = 0;
  while (iteration < options.max_iterations) {
    ++iteration;
    if (g.lpNorm<Eigen::Infinity>() <= options.gradient_tolerance) break;
    Eigen::Matrix3d damped = h;
    damped.diagonal() += lambda * h.diagonal();
    const Eigen::LDLT<Eigen::Matrix3d> ldlt(damped);
    const Eigen::Vector3d step = -ldlt.solve(g);
    if (ldlt.info() != Eigen::Success || !step.allFinite()) {
      lambda *= refused_factor;
      refused_factor *= 2;
      if (lambda > 1e16) break;
      continue;
    }
    if (step.norm() <= options.parameter_tolerance * (x->norm() + 1e-12)) {
      break;
    }
    const Eigen::Vector3d candidate = *x + step;
    double new_cost;
    if (Linearise(obs, candidate, loss, &new_cost, nullptr, nullptr) &&
        new_cost < cost) {
      const double decrease = (cost - new_cost) / cost;
      *x = candidate;
      cost = new_cost;
      lambda = std::max(1e-12, lambda / 3);
      refused_factor = 2;
      if (decrease < options.function_tolerance) break;
      Linearise(obs, *x, loss, &cost, &h, &g);
    } else {
      lambda *= refused_factor;
      refused_factor *= 2;
      if (lambda > 1e16) break;
    }
  }
  out.final_cost = cost;
  out.iterations = iteration;
  return out;
}

}  // namespace vantage::internal
