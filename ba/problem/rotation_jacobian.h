// Angle-axis rotation and its left Jacobian, shared by the analytic
// reprojection Jacobians and the pose covariance.
//
// With R(w) = Exp([w]x), a small change dw moves the rotation by
// R(w + dw) ~ Exp([J_l(w) dw]x) R(w), where
//   J_l(w) = I + (1 - cos t)/t^2 [w]x + (t - sin t)/t^3 [w]x^2,  t = |w|,
// so d(R X)/dw = -[R X]x J_l(w).
#pragma once

#include <Eigen/Core>
#include <cmath>

namespace vantage {

struct RotationWithJacobian {
  Eigen::Matrix3d rotation;
  Eigen::Matrix3d left_jacobian;
};

inline Eigen::Matrix3d Skew(const Eigen::Vector3d& v) {
  Eigen::Matrix3d m;
  m << 0, -v.z(), v.y(), v.z(), 0, -v.x(), -v.y(), v.x(), 0;
  return m;
}

inline RotationWithJacobian AngleAxisRotation(const double* angle_axis) {
  const Eigen::Vector3d w(angle_axis[0], angle_axis[1], angle_axis[2]);
  const double t2 = w.squaredNorm();
  double s, c, b;  // sin t / t, (1 - cos t) / t^2, (t - sin t) / t^3
  if (t2 > 1e-8) {
    const double t = std::sqrt(t2);
    const double sin_t = std::sin(t), cos_t = std::cos(t);
    s = sin_t / t;
    c = (1.0 - cos_t) / t2;
    b = (t - sin_t) / (t2 * t);
  } else {
    // Taylor series: exact to double precision below t ~ 1e-4.
    s = 1.0 - t2 / 6.0;
    c = 0.5 - t2 / 24.0;
    b = 1.0 / 6.0 - t2 / 120.0;
  }
  const Eigen::Matrix3d k = Skew(w);
  const Eigen::Matrix3d k2 = k * k;
  RotationWithJacobian out;
  out.rotation = Eigen::Matrix3d::Identity() + s * k + c * k2;
  out.left_jacobian = Eigen::Matrix3d::Identity() + c * k + b * k2;
  return out;
}

}  // namespace vantage
