#include "ba/native/schur_product.h"

#include <Eigen/Core>
#include <algorithm>

#include "ba/native/observation_jacobian.h"

namespace vantage::internal {

namespace {
using Eigen::Map;
}  // namespace

void MultiplyExplicit(const SchurSystem& system, const double* x, double* y) {
  const NativeProblem& p = system.problem();
  const SchurPattern& pattern = system.pattern();
  std::fill(y, y + p.reduced_size(), 0.0);
  for (int j = 0; j < pattern.num_blocks(); ++j) {
    const int sj = p.blocks()[j].size;
    const int oj = p.blocks()[j].offset;
    const int width = pattern.row_width(j);
    const double* strip_j = system.strip(j);
    for (size_t n = 0; n < pattern.row_cols(j).size(); ++n) {
      const int k = pattern.row_cols(j)[n];
      const int sk = p.blocks()[k].size;
      const int ok = p.blocks()[k].offset;
      const double* blk = strip_j + pattern.col_offset(j, static_cast<int>(n));
      // The strip holds the upper triangle: block (j, k) adds to y_j, and
      // its transpose (k, j) to y_k.
      for (int r = 0; r < sj; ++r) {
        const double* row = blk + static_cast<int64_t>(r) * width;
        double sum = 0;
        for (int c = 0; c < sk; ++c) sum += row[c] * x[ok + c];
        y[oj + r] += sum;
        if (k != j) {
          for (int c = 0; c < sk; ++c) y[ok + c] += row[c] * x[oj + r];
        }
      }
    }
  }
}

ImplicitSchurProduct::ImplicitSchurProduct(const NativeProblem& problem)
    : point_t_(3 * problem.num_points(), 0.0) {}

void ImplicitSchurProduct::Multiply(const SchurSystem& system, const double* x,
                                    double* y, ThreadPool& pool) {
  const NativeProblem& p = system.problem();
  const auto& obs = p.observations();
  // t_i = (V + Dp)^-1 sum_a J_pa^T (J_ca x): per point.
  pool.ParallelFor(p.num_point_chunks(), [&](int64_t c) {
    for (int i = p.chunk_begin(c); i < p.chunk_begin(c + 1); ++i) {
      Eigen::Vector3d t = Eigen::Vector3d::Zero();
      if (p.point_variable(i)) {
        for (int64_t a = p.point_begin(i); a < p.point_begin(i + 1); ++a) {
          const NativeObservation& o = obs[a];
          const Eigen::Vector2d e = CameraJacobianTimes(p, o, x);
          t.noalias() +=
              Map<const Mat23>(PointJacobian(p.values(o), o)).transpose() * e;
        }
        t = Map<const Mat33>(system.point_inverse(i)) * t;
      }
      Map<Eigen::Vector3d>{&point_t_[3 * i]} = t;
    }
  });
  // y_j = sum_a J_ca^T (J_ca x_j + (slot partner) - J_pa t_i), per block.
  const std::vector<double>& dc = system.camera_damping();
  const std::vector<int>& row_order = system.schedule().row_order();
  pool.ParallelFor(static_cast<int64_t>(p.blocks().size()), [&](int64_t t) {
    const int j = row_order[t];
    const ReducedBlock& b = p.blocks()[j];
    double* out = y + b.offset;
    std::fill(out, out + b.size, 0.0);
    for (int64_t e = p.row_begin(j); e < p.row_begin(j + 1); ++e) {
      const uint64_t entry = p.row_entry(e);
      const NativeObservation& o = obs[entry >> 1];
      const double* v = p.values(o);
      Eigen::Vector2d u = CameraJacobianTimes(p, o, x);
      if (o.point_variable) {
        u.noalias() -= Map<const Mat23>(PointJacobian(v, o)) *
                       Map<const Eigen::Vector3d>(&point_t_[3 * o.point]);
      }
      const double* jac = SlotJacobian(v, o, entry & 1);
      for (int c = 0; c < b.size; ++c) {
        out[c] += jac[c] * u[0] + jac[b.size + c] * u[1];
      }
    }
    // Damping and held pivots, as on the formed diagonal.
    for (int c = 0; c < b.size; ++c)
      out[c] += dc[b.offset + c] * x[b.offset + c];
    for (int c : b.held) out[c] = x[b.offset + c];
  });
}

double ImplicitProductFlops(const NativeProblem& problem) {
  // Per observation, a multiply and an add counted apart: J_c x in both
  // passes (2 x 2 (s0 + s1) each), J_p^T e and J_p t (12 each), and the
  // 3x3 product with (V + Dp)^-1 (18; a point's, counted per observation:
  // an estimate on the high side).
  double flops = 0;
  for (const NativeObservation& o : problem.observations()) {
    flops += 2.0 * 2 * (o.size[0] + o.size[1]) * 2 + 2.0 * 12 + 18;
  }
  return flops;
}

}  // namespace vantage::internal
