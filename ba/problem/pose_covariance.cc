#include "ba/problem/pose_covariance.h"

#include <algorithm>

#include <Eigen/Dense>
#include <Eigen/Eigenvalues>
#include <cmath>

#include "ba/problem/pose_block_inverse.h"
#include "ba/problem/rotation_jacobian.h"

namespace vantage::internal {

namespace {

std::vector<int> TangentToAmbient(int size, const std::vector<int>& held) {
  std::vector<int> map;
  for (int i = 0; i < size; ++i) {
    if (std::find(held.begin(), held.end(), i) == held.end()) map.push_back(i);
  }
  return map;
}

}  // namespace

CovarianceColumns MakeCovarianceColumns(const BaLayout& layout) {
  CovarianceColumns c;
  for (const PoseBlock& b : layout.pose_blocks()) {
    c.any_pose_held = c.any_pose_held || b.constant || !b.held_indices.empty();
    if (!b.used || b.constant) {
      c.pose_offset.push_back(-1);
      c.pose_ambient.emplace_back();
      continue;
    }
    c.pose_offset.push_back(c.size);
    c.pose_ambient.push_back(TangentToAmbient(b.size, b.held_indices));
    c.size += static_cast<int>(c.pose_ambient.back().size());
  }
  for (const IntrinsicsBlock& b : layout.intrinsics_blocks()) {
    if (!b.used || b.constant) {
      c.intrinsics_offset.push_back(-1);
      c.intrinsics_ambient.emplace_back();
      continue;
    }
    c.intrinsics_offset.push_back(c.size);
    c.intrinsics_ambient.push_back(TangentToAmbient(b.size, b.held_indices));
    c.size += static_cast<int>(c.intrinsics_ambient.back().size());
  }
  return c;
}

PoseCovarianceResult PoseCovarianceFromSchur(const BaLayout& layout,
                                             const CovarianceColumns& columns,
                                             const BlockSymmetricMatrix& s,
                                             double cost, int num_residuals,
                                             int num_variable_points,
                                             CovarianceSolver solver) {
  PoseCovarianceResult result;
  const int n_c = columns.size;
  const int gauge_dof = columns.any_pose_held ? 0 : 7;
  const int dof = num_residuals - (n_c + 3 * num_variable_points - gauge_dof);
  result.sigma2 = dof > 0 ? 2.0 * cost / dof : 0.0;

  const std::vector<Eigen::MatrixXd> blocks =
      PoseBlockInverse(layout, columns, s, &solver);
  result.solver = solver;

  for (size_t i = 0; i < layout.pose_blocks().size(); ++i) {
    const PoseBlock& b = layout.pose_blocks()[i];
    PoseUncertainty u;
    if (columns.pose_offset[i] >= 0) {
      // 6x6 covariance of (angle-axis, translation); held coordinates 0.
      Eigen::Matrix<double, 6, 6> pose_cov =
          Eigen::Matrix<double, 6, 6>::Zero();
      const auto& ambient = columns.pose_ambient[i];
      for (size_t a = 0; a < ambient.size(); ++a) {
        for (size_t c = 0; c < ambient.size(); ++c) {
          if (ambient[a] < 6 && ambient[c] < 6) {
            pose_cov(ambient[a], ambient[c]) = result.sigma2 * blocks[i](a, c);
          }
        }
      }
      const RotationWithJacobian rot = AngleAxisRotation(b.data);
      const Eigen::Vector3d t(b.data[3], b.data[4], b.data[5]);
      // C = -R^T t: dC/dw = -R^T [t]x J_l, dC/dt = -R^T.
      Eigen::Matrix<double, 3, 6> g;
      g.leftCols<3>() = -rot.rotation.transpose() * Skew(t) * rot.left_jacobian;
      g.rightCols<3>() = -rot.rotation.transpose();
      const Eigen::Matrix3d cov_c = g * pose_cov * g.transpose();
      const Eigen::Matrix3d cov_phi = rot.left_jacobian *
                                      pose_cov.topLeftCorner<3, 3>() *
                                      rot.left_jacobian.transpose();
      const double max_c = Eigen::SelfAdjointEigenSolver<Eigen::Matrix3d>(
                               cov_c, Eigen::EigenvaluesOnly)
                               .eigenvalues()
                               .maxCoeff();
      const double max_phi = Eigen::SelfAdjointEigenSolver<Eigen::Matrix3d>(
                                 cov_phi, Eigen::EigenvaluesOnly)
                                 .eigenvalues()
                                 .maxCoeff();
      u.position_std = std::sqrt(std::max(0.0, max_c));
      u.rotation_std_deg = std::sqrt(std::max(0.0, max_phi)) * 180.0 / M_PI;
      u.position_axis_std = cov_c.diagonal().cwiseMax(0.0).cwiseSqrt();
      u.pose_covariance = pose_cov;
    }
    result.per_image[b.image_id] = u;
  }
  return result;
}

}  // namespace vantage::internal
