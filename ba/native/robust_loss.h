// Internal to ba/native: robust losses and their corrector, as Ceres defines
// them, so that costs are comparable between the two backends.
//
// A loss rho(s) of the squared residual norm s = |r|^2 enters the cost as
// rho(s) / 2. Levenberg-Marquardt works on a corrected residual and
// Jacobian (Triggs et al., "Bundle adjustment - a modern synthesis", sec.
// 4.3, as Ceres' Corrector): with a = 1 - sqrt(1 + 2 s rho''/rho'),
//   r~ = sqrt(rho') / (1 - a) r,   J~ = sqrt(rho') (I - a r r^T / s) J,
// whose Gauss-Newton model matches rho's second-order expansion. Where
// rho'' <= 0 (Huber and Cauchy everywhere) this is plain reweighting by
// sqrt(rho').
#pragma once

#include "ba/problem/bundle_adjustment_options.h"

namespace vantage::internal {

struct LossValue {
  double rho = 0;   // rho(s)
  double rho1 = 1;  // rho'(s)
  double rho2 = 0;  // rho''(s)
};

class RobustLoss {
 public:
  RobustLoss(LossType type, double scale);
  LossValue Evaluate(double s) const;

  // Corrects a 2-vector residual and its Jacobian blocks in place (nothing
  // to correct for kSquared): block b of the `count` is row-major 2 x
  // sizes[b] at jacobians[b], or null (skipped). Returns rho(s).
  double Correct(double* residual, double* const* jacobians, const int* sizes,
                 int count) const;

 private:
  LossType type_;
  double a_;  // scale
  double b_;  // scale^2
};

}  // namespace vantage::internal
