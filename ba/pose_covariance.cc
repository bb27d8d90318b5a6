#include "ba/pose_covariance.h"

#include <ceres/crs_matrix.h>

#include <algorithm>

#include <Eigen/Cholesky>
#include <Eigen/Dense>
#include <Eigen/Eigenvalues>
#include <cmath>
#include <unordered_map>

#include "ba/ba_problem.h"
#include "ba/reprojection_cache.h"
#include "ba/rotation_jacobian.h"

namespace vantage::internal {

namespace {

std::vector<int> TangentToAmbient(int size, const std::vector<int>& held) {
  std::vector<int> map;
  for (int i = 0; i < size; ++i) {
    if (std::find(held.begin(), held.end(), i) == held.end()) map.push_back(i);
  }
  return map;
}

// Moore-Penrose inverse, for a gauge left free (seven null directions).
Eigen::MatrixXd PseudoInverse(const Eigen::MatrixXd& s) {
  Eigen::SelfAdjointEigenSolver<Eigen::MatrixXd> eig(s);
  const Eigen::VectorXd& values = eig.eigenvalues();
  const double cutoff = values.cwiseAbs().maxCoeff() * 1e-10;
  Eigen::VectorXd inv = Eigen::VectorXd::Zero(values.size());
  for (int i = 0; i < values.size(); ++i) {
    if (values[i] > cutoff) inv[i] = 1.0 / values[i];
  }
  return eig.eigenvectors() * inv.asDiagonal() * eig.eigenvectors().transpose();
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

PoseCovarianceResult EstimatePoseCovariance(BaProblem& ba) {
  ceres::Problem& problem = ba.problem();
  const CovarianceColumns columns = MakeCovarianceColumns(ba.layout());

  // Columns: variable camera-side blocks first, then the variable points.
  ceres::Problem::EvaluateOptions eval;
  eval.num_threads = kCeresThreads;  // the cache evaluates in parallel
  for (size_t i = 0; i < ba.pose_blocks().size(); ++i) {
    if (columns.pose_offset[i] >= 0) {
      eval.parameter_blocks.push_back(ba.pose_blocks()[i].data);
    }
  }
  for (size_t i = 0; i < ba.intrinsics_blocks().size(); ++i) {
    if (columns.intrinsics_offset[i] >= 0) {
      eval.parameter_blocks.push_back(ba.intrinsics_blocks()[i].data);
    }
  }
  const int n_c = columns.size;
  int num_points = 0;
  for (double* p : ba.point_blocks()) {
    if (problem.IsParameterBlockConstant(p)) continue;
    eval.parameter_blocks.push_back(p);
    ++num_points;
  }

  double cost = 0;
  ceres::CRSMatrix jac;
  problem.Evaluate(eval, &cost, nullptr, nullptr, &jac);

  // Accumulate H_cc (dense), and per point H_pp and H_cp (sparse columns).
  Eigen::MatrixXd h_cc = Eigen::MatrixXd::Zero(n_c, n_c);
  std::vector<Eigen::Matrix3d> h_pp(num_points, Eigen::Matrix3d::Zero());
  std::vector<std::unordered_map<int, Eigen::Vector3d>> h_cp(num_points);
  std::vector<std::pair<int, double>> cam;
  for (int r = 0; r < jac.num_rows; ++r) {
    cam.clear();
    Eigen::Vector3d b = Eigen::Vector3d::Zero();
    int point = -1;
    for (int k = jac.rows[r]; k < jac.rows[r + 1]; ++k) {
      const int col = jac.cols[k];
      if (col < n_c) {
        cam.emplace_back(col, jac.values[k]);
      } else {
        point = (col - n_c) / 3;
        b[(col - n_c) % 3] = jac.values[k];
      }
    }
    for (const auto& [ci, vi] : cam) {
      for (const auto& [cj, vj] : cam) h_cc(ci, cj) += vi * vj;
    }
    if (point < 0) continue;
    h_pp[point] += b * b.transpose();
    for (const auto& [ci, vi] : cam) {
      auto [it, inserted] =
          h_cp[point].try_emplace(ci, Eigen::Vector3d::Zero());
      it->second += vi * b;
    }
  }

  // Schur complement of the points.
  Eigen::MatrixXd s = h_cc;
  for (int p = 0; p < num_points; ++p) {
    Eigen::FullPivLU<Eigen::Matrix3d> lu(h_pp[p]);
    if (!lu.isInvertible()) continue;  // a point that constrains nothing
    const Eigen::Matrix3d v_inv = lu.inverse();
    for (const auto& [ci, wi] : h_cp[p]) {
      const Eigen::RowVector3d wi_v = wi.transpose() * v_inv;
      for (const auto& [cj, wj] : h_cp[p]) s(ci, cj) -= wi_v.dot(wj);
    }
  }

  return PoseCovarianceFromSchur(ba.layout(), columns, s, cost, jac.num_rows,
                                 num_points);
}

PoseCovarianceResult PoseCovarianceFromSchur(const BaLayout& layout,
                                             const CovarianceColumns& columns,
                                             const Eigen::MatrixXd& s,
                                             double cost, int num_residuals,
                                             int num_variable_points) {
  PoseCovarianceResult result;
  const int n_c = columns.size;
  const int gauge_dof = columns.any_pose_held ? 0 : 7;
  const int dof = num_residuals - (n_c + 3 * num_variable_points - gauge_dof);
  result.sigma2 = dof > 0 ? 2.0 * cost / dof : 0.0;

  Eigen::MatrixXd cov;
  Eigen::LLT<Eigen::MatrixXd> llt(s);
  if (n_c > 0 && llt.info() == Eigen::Success && gauge_dof == 0) {
    cov = llt.solve(Eigen::MatrixXd::Identity(n_c, n_c));
  } else if (n_c > 0) {
    cov = PseudoInverse(s);
  }
  cov *= result.sigma2;

  for (size_t i = 0; i < layout.pose_blocks().size(); ++i) {
    const PoseBlock& b = layout.pose_blocks()[i];
    PoseUncertainty u;
    if (columns.pose_offset[i] >= 0) {
      // 6x6 covariance of (angle-axis, translation); held coordinates 0.
      Eigen::Matrix<double, 6, 6> pose_cov =
          Eigen::Matrix<double, 6, 6>::Zero();
      const auto& ambient = columns.pose_ambient[i];
      const int offset = columns.pose_offset[i];
      for (size_t a = 0; a < ambient.size(); ++a) {
        for (size_t c = 0; c < ambient.size(); ++c) {
          if (ambient[a] < 6 && ambient[c] < 6) {
            pose_cov(ambient[a], ambient[c]) = cov(offset + a, offset + c);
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
