#include "ba/ceres/ceres_pose_covariance.h"

#include <ceres/crs_matrix.h>

#include <Eigen/Dense>
#include <unordered_map>
#include <vector>

#include "ba/ceres/reprojection_cache.h"

namespace vantage::internal {

PoseCovarianceResult EstimatePoseCovariance(CeresProblem& ba) {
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

}  // namespace vantage::internal
