#include "ba/native/native_covariance.h"

#include <Eigen/Core>
#include <Eigen/LU>

#include "ba/native/observation_jacobian.h"

namespace vantage::internal {

PoseCovarianceResult EstimateNativePoseCovariance(const BaLayout& layout,
                                                  const NativeProblem& problem,
                                                  double cost) {
  // Reduced coordinate -> covariance column (-1 for held coordinates).
  const CovarianceColumns columns = MakeCovarianceColumns(layout);
  std::vector<int> column_of(problem.reduced_size(), -1);
  auto map_block = [&](int reduced, int offset,
                       const std::vector<int>& ambient) {
    if (reduced < 0 || offset < 0) return;
    const ReducedBlock& b = problem.blocks()[reduced];
    for (size_t t = 0; t < ambient.size(); ++t) {
      column_of[b.offset + ambient[t]] = offset + static_cast<int>(t);
    }
  };
  for (size_t i = 0; i < layout.pose_blocks().size(); ++i) {
    map_block(problem.pose_reduced_block(i), columns.pose_offset[i],
              columns.pose_ambient[i]);
  }
  for (size_t i = 0; i < layout.intrinsics_blocks().size(); ++i) {
    map_block(problem.intrinsics_reduced_block(i), columns.intrinsics_offset[i],
              columns.intrinsics_ambient[i]);
  }

  const int n = columns.size;
  Eigen::MatrixXd s = Eigen::MatrixXd::Zero(n, n);
  const auto& obs = problem.observations();
  // Per observation of a point: its camera Jacobian as (column, 2-vector)
  // pairs.
  std::vector<std::vector<std::pair<int, Eigen::Vector2d>>> per_obs;
  int num_points = 0;
  for (int i = 0; i < problem.num_points(); ++i) {
    const int64_t begin = problem.point_begin(i);
    const int64_t end = problem.point_begin(i + 1);
    per_obs.assign(end - begin, {});
    Eigen::Matrix3d v = Eigen::Matrix3d::Zero();
    std::vector<Mat23> jp(end - begin);
    for (int64_t x = begin; x < end; ++x) {
      const NativeObservation& o = obs[x];
      const double* val = problem.values(o);
      auto& list = per_obs[x - begin];
      for (int slot = 0; slot < 2; ++slot) {
        if (o.block[slot] < 0) continue;
        const ReducedBlock& b = problem.blocks()[o.block[slot]];
        const double* jac = SlotJacobian(val, o, slot);
        for (int c = 0; c < b.size; ++c) {
          const int col = column_of[b.offset + c];
          if (col >= 0) {
            list.emplace_back(col, Eigen::Vector2d(jac[c], jac[b.size + c]));
          }
        }
      }
      jp[x - begin] = Eigen::Map<const Mat23>(PointJacobian(val, o));
      if (o.point_variable) v += jp[x - begin].transpose() * jp[x - begin];
      for (const auto& [ci, vi] : list) {
        for (const auto& [cj, vj] : list) s(ci, cj) += vi.dot(vj);
      }
    }
    if (!problem.point_variable(i)) continue;
    ++num_points;
    Eigen::FullPivLU<Eigen::Matrix3d> lu(v);
    if (!lu.isInvertible()) continue;  // a point that constrains nothing
    const Eigen::Matrix3d v_inv = lu.inverse();
    // W_c = sum over observations of J_c^T J_p, per column.
    std::vector<std::pair<int, Eigen::Vector3d>> w;
    for (size_t a = 0; a < per_obs.size(); ++a) {
      for (const auto& [col, jc] : per_obs[a]) {
        w.emplace_back(col, jp[a].transpose() * jc);
      }
    }
    for (const auto& [ci, wi] : w) {
      const Eigen::RowVector3d wi_v = wi.transpose() * v_inv;
      for (const auto& [cj, wj] : w) s(ci, cj) -= wi_v.dot(wj);
    }
  }
  return PoseCovarianceFromSchur(layout, columns, s, cost,
                                 2 * static_cast<int>(obs.size()), num_points);
}

}  // namespace vantage::internal
