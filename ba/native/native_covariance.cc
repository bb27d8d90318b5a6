#include "ba/native/native_covariance.h"

#include <Eigen/Core>

#include "ba/native/observation_jacobian.h"
#include "ba/problem/schur_of_points.h"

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

  // Each observation gives two rows: its camera-side entries by column and
  // its point Jacobian row.
  SchurOfPoints schur(columns);
  const auto& obs = problem.observations();
  std::vector<std::pair<int, double>> row[2];
  int num_points = 0;
  for (int i = 0; i < problem.num_points(); ++i) {
    for (int64_t x = problem.point_begin(i); x < problem.point_begin(i + 1);
         ++x) {
      const NativeObservation& o = obs[x];
      const double* val = problem.values(o);
      row[0].clear();
      row[1].clear();
      for (int slot = 0; slot < 2; ++slot) {
        if (o.block[slot] < 0) continue;
        const ReducedBlock& b = problem.blocks()[o.block[slot]];
        const double* jac = SlotJacobian(val, o, slot);
        for (int c = 0; c < b.size; ++c) {
          const int col = column_of[b.offset + c];
          if (col < 0) continue;
          row[0].emplace_back(col, jac[c]);
          row[1].emplace_back(col, jac[b.size + c]);
        }
      }
      const Mat23 jp = Eigen::Map<const Mat23>(PointJacobian(val, o));
      for (int r = 0; r < 2; ++r) {
        schur.AddRow(row[r], o.point_variable ? jp.row(r).data() : nullptr);
      }
    }
    schur.EndPoint(problem.point_variable(i));
    if (problem.point_variable(i)) ++num_points;
  }
  return PoseCovarianceFromSchur(layout, columns, schur.matrix(), cost,
                                 2 * static_cast<int>(obs.size()), num_points);
}

}  // namespace vantage::internal
