#include "ba/native/native_covariance.h"

#include <Eigen/Core>
#include <algorithm>
#include <vector>

#include "ba/native/observation_jacobian.h"
#include "ba/problem/schur_of_points.h"

namespace vantage::internal {

namespace {

// Reduced coordinate -> covariance column (-1 for held coordinates).
std::vector<int> CovarianceColumnOf(const BaLayout& layout,
                                    const NativeProblem& problem,
                                    const CovarianceColumns& columns) {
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
  return column_of;
}

// S over the covariance columns from the system's undamped Schur
// complement: the same matrix as point-by-point assembly, formed by the
// BA's own kernels on its threads (bonsai, 292 images and 730k
// observations: 0.63 s assembled point by point on one thread). False if
// some point's undamped block is not positive definite, or the solver
// never formed S.
bool FormedSchur(const NativeProblem& problem, SchurSystem& system,
                 ThreadPool& pool, const std::vector<int>& column_of,
                 BlockSymmetricMatrix* s) {
  // Only where the solver formed S itself: an implicit one (PCG) was
  // chosen because S's values would not fit, and assembly point by point
  // holds only the covariance's copy.
  if (system.values().empty()) return false;
  // V is the last Jacobian evaluation's: the minimiser sums it with every
  // evaluation, and the last was of the solution.
  const std::vector<double> no_point_damping(3 * problem.num_points(), 0.0);
  const bool eliminated = system.Eliminate(
      no_point_damping.data(),
      [](const std::vector<double>& diag_u, double* dc) {
        std::fill(dc, dc + diag_u.size(), 0.0);
      },
      /*form_s=*/true, pool);
  if (!eliminated) return false;
  const auto& blocks = problem.blocks();
  // Each reduced block is (at most) one covariance block.
  std::vector<int> cov_block(blocks.size(), -1);
  for (size_t j = 0; j < blocks.size(); ++j) {
    for (int r = 0; r < blocks[j].size && cov_block[j] < 0; ++r) {
      const int column = column_of[blocks[j].offset + r];
      if (column >= 0) cov_block[j] = s->block_of(column);
    }
  }
  const SchurPattern& pattern = system.pattern();
  for (int j = 0; j < pattern.num_blocks(); ++j) {
    if (cov_block[j] < 0) continue;
    const double* strip = system.strip(j);
    const int width = pattern.row_width(j);
    const auto& cols = pattern.row_cols(j);
    for (size_t n = 0; n < cols.size(); ++n) {
      const int k = cols[n];
      if (cov_block[k] < 0) continue;
      // Stored as (a, b) with a >= b, column-major: S_jk or its transpose.
      const bool swap = cov_block[j] < cov_block[k];
      const int a = swap ? cov_block[k] : cov_block[j];
      const int b = swap ? cov_block[j] : cov_block[k];
      double* out = s->Block(a, b);
      const int rows_a = s->block_size(a);
      const double* blk = strip + pattern.col_offset(j, static_cast<int>(n));
      for (int r = 0; r < blocks[j].size; ++r) {
        const int row = column_of[blocks[j].offset + r];
        if (row < 0) continue;
        for (int c = 0; c < blocks[k].size; ++c) {
          const int col = column_of[blocks[k].offset + c];
          // A diagonal block's upper half (as the dense solver reads it),
          // mirrored.
          if (col < 0 || (j == k && col < row)) continue;
          const double v = blk[static_cast<int64_t>(r) * width + c];
          const int ra = (swap ? col : row) - s->block_start(a);
          const int cb = (swap ? row : col) - s->block_start(b);
          out[ra + cb * rows_a] = v;
          if (j == k) out[cb + ra * rows_a] = v;
        }
      }
    }
  }
  return true;
}

// The same S assembled point by point from the observations' rows.
BlockSymmetricMatrix AssembledSchur(const NativeProblem& problem,
                                    const CovarianceColumns& columns,
                                    const std::vector<int>& column_of) {
  // Each observation gives two rows: its camera-side entries by column and
  // its point Jacobian row.
  SchurOfPoints schur(columns);
  const auto& obs = problem.observations();
  std::vector<std::pair<int, double>> row[2];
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
  }
  return schur.matrix();
}

}  // namespace

PoseCovarianceResult EstimateNativePoseCovariance(const BaLayout& layout,
                                                  const NativeProblem& problem,
                                                  SchurSystem& system,
                                                  ThreadPool& pool,
                                                  double cost) {
  const CovarianceColumns columns = MakeCovarianceColumns(layout);
  const std::vector<int> column_of =
      CovarianceColumnOf(layout, problem, columns);
  BlockSymmetricMatrix s(columns);
  if (!FormedSchur(problem, system, pool, column_of, &s)) {
    s = AssembledSchur(problem, columns, column_of);
  }
  int num_points = 0;
  for (int i = 0; i < problem.num_points(); ++i) {
    if (problem.point_variable(i)) ++num_points;
  }
  return PoseCovarianceFromSchur(
      layout, columns, s, cost,
      2 * static_cast<int>(problem.observations().size()), num_points);
}

}  // namespace vantage::internal
