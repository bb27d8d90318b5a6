#include "ba/problem/gauge_null_space.h"

#include <Eigen/LU>
#include <Eigen/QR>

#include "ba/problem/pose_covariance.h"
#include "ba/problem/rotation_jacobian.h"

namespace vantage::internal {

Eigen::MatrixXd GaugeNullSpace(const BaLayout& layout,
                               const CovarianceColumns& columns) {
  Eigen::MatrixXd n = Eigen::MatrixXd::Zero(columns.size, 7);
  for (size_t i = 0; i < layout.pose_blocks().size(); ++i) {
    const int offset = columns.pose_offset[i];
    if (offset < 0) continue;
    const PoseBlock& b = layout.pose_blocks()[i];
    const RotationWithJacobian rot = AngleAxisRotation(b.data);
    const Eigen::Vector3d t(b.data[3], b.data[4], b.data[5]);
    // Rows per pose coordinate; columns: rotation (3), translation (3),
    // scale. R Exp(-[a]x) = Exp(-[R a]x) R, and J_l dw is the left
    // increment, hence dw = -J_l^-1 R a.
    Eigen::Matrix<double, 6, 7> g = Eigen::Matrix<double, 6, 7>::Zero();
    g.topLeftCorner<3, 3>() = -rot.left_jacobian.inverse() * rot.rotation;
    g.block<3, 3>(3, 3) = -rot.rotation;
    g.block<3, 1>(3, 6) = t;
    const auto& ambient = columns.pose_ambient[i];
    for (size_t a = 0; a < ambient.size(); ++a) {
      if (ambient[a] < 6) n.row(offset + a) = g.row(ambient[a]);
    }
  }
  // Orthonormalise (thin Q of the QR factorisation).
  Eigen::HouseholderQR<Eigen::MatrixXd> qr(n);
  return qr.householderQ() * Eigen::MatrixXd::Identity(columns.size, 7);
}

}  // namespace vantage::internal
