#include "ba/native/robust_loss.h"

#include <cmath>
#include <limits>

namespace vantage::internal {

namespace {
// Ceres' floor on rho', so that far outliers keep a usable Jacobian.
constexpr double kMinRho1 = std::numeric_limits<double>::min();
}  // namespace

RobustLoss::RobustLoss(LossType type, double scale)
    : type_(type), a_(scale), b_(scale * scale) {}

LossValue RobustLoss::Evaluate(double s) const {
  LossValue v;
  switch (type_) {
    case LossType::kSquared:
      v.rho = s;
      break;
    case LossType::kHuber:
      if (s > b_) {
        const double r = std::sqrt(s);
        v.rho = 2.0 * a_ * r - b_;
        v.rho1 = std::max(kMinRho1, a_ / r);
        v.rho2 = -v.rho1 / (2.0 * s);
      } else {
        v.rho = s;
      }
      break;
    case LossType::kCauchy: {
      const double c = 1.0 / b_;
      const double sum = 1.0 + s * c;
      const double inv = 1.0 / sum;
      v.rho = b_ * std::log(sum);
      v.rho1 = std::max(kMinRho1, inv);
      v.rho2 = -c * inv * inv;
      break;
    }
  }
  return v;
}

double RobustLoss::Correct(double* residual, double* const* jacobians,
                           const int* sizes, int count) const {
  const double s = residual[0] * residual[0] + residual[1] * residual[1];
  const LossValue v = Evaluate(s);
  if (type_ == LossType::kSquared) return v.rho;
  const double sqrt_rho1 = std::sqrt(v.rho1);
  if (s == 0.0 || v.rho2 <= 0.0) {
    residual[0] *= sqrt_rho1;
    residual[1] *= sqrt_rho1;
    for (int b = 0; b < count; ++b) {
      if (!jacobians[b]) continue;
      for (int i = 0; i < 2 * sizes[b]; ++i) jacobians[b][i] *= sqrt_rho1;
    }
    return v.rho;
  }
  // Triggs' correction (rho'' > 0, e.g. a user-defined loss).
  const double d = 1.0 + 2.0 * s * v.rho2 / v.rho1;
  const double alpha = 1.0 - std::sqrt(d);
  const double alpha_sq_norm = alpha / s;
  const double r0 = residual[0], r1 = residual[1];
  for (int b = 0; b < count; ++b) {
    double* j = jacobians[b];
    if (!j) continue;
    const int n = sizes[b];
    for (int c = 0; c < n; ++c) {
      const double rj = r0 * j[c] + r1 * j[n + c];  // (r^T J) column c
      j[c] = sqrt_rho1 * (j[c] - alpha_sq_norm * r0 * rj);
      j[n + c] = sqrt_rho1 * (j[n + c] - alpha_sq_norm * r1 * rj);
    }
  }
  const double scaling = sqrt_rho1 / (1.0 - alpha);
  residual[0] *= scaling;
  residual[1] *= scaling;
  return v.rho;
}

}  // namespace vantage::internal
