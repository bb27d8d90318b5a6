#include "ba/native/schur_former.h"

#include <Eigen/Core>
#include <algorithm>
#include <vector>

#include "ba/native/observation_jacobian.h"
#include "ba/native/schur_kernels.h"

namespace vantage::internal {

namespace {

using Eigen::Dynamic;
using Eigen::Map;
using Eigen::OuterStride;
using Eigen::RowMajor;

// Largest reduced block: a pose with a RADIAL camera merged (6 + 5).
constexpr int kMaxBlock = 11;
template <int kC>
using JacMap = Map<const Eigen::Matrix<double, 2, kC, RowMajor, 2,
                                       kC == Dynamic ? kMaxBlock : kC>>;
// Row entries ahead whose data FormRowRange prefetches: about the memory
// latency (~100 ns) over the work of one entry (~20-40 ns).
constexpr int64_t kPrefetchAhead = 4;
constexpr int kCacheLineBytes = 64;  // what one prefetch brings
// Values per task when the partitions' copies are added: a task long
// enough that handing it out costs nothing next to it (16k values: 4 x
// 128 KB read), with enough tasks to share between the threads.
constexpr int64_t kValuesPerSumTask = int64_t{1} << 14;

// A slot-1 block of a point's observations and W = sum of C_y J_b(y) over
// the observations y that have it (3 x size, row-major).
struct SharedTerm {
  int block = -1;
  int size = 0;
  double w[3 * kMaxBlock];
};

}  // namespace

SchurFormer::SchurFormer(const NativeProblem& problem,
                         const SchurPattern& pattern,
                         const SchurSchedule& schedule)
    : problem_(problem), pattern_(pattern), schedule_(schedule) {}

void SchurFormer::Form(const double* p, bool form_s, bool with_gradient,
                       const Output& out, ThreadPool& pool) {
  const Pass pass{p, form_s, with_gradient, out};
  // Kernels compiled for the block size when every block has it (6: poses,
  // 9: BAL cameras, 10: a pose and a pinhole camera merged).
  const bool by_points = schedule_.by_points();
  switch (problem_.uniform_block_size()) {
    case 6:
      by_points ? FormByPoints<6>(pass, pool) : FormRows<6>(pass, pool);
      break;
    case 9:
      by_points ? FormByPoints<9>(pass, pool) : FormRows<9>(pass, pool);
      break;
    case 10:
      by_points ? FormByPoints<10>(pass, pool) : FormRows<10>(pass, pool);
      break;
    default:
      by_points ? FormByPoints<Dynamic>(pass, pool)
                : FormRows<Dynamic>(pass, pool);
      break;
  }
}

// S_jk += J_a^T N J_b for the row entries [begin, end) of block row j, and
// the row's right-hand side; `pos` maps block k to its offset in the strip
// row (-1: not formed).
template <int kC>
void SchurFormer::FormRowRange(const Pass& pass, int j, int64_t begin,
                               int64_t end, double* out, int width,
                               const int32_t* pos) {
  const NativeProblem& p = problem_;
  const auto& obs = p.observations();
  const double* pq = pass.p;
  // Fixed-size kernels have one slot (no observation uses slot 1).
  constexpr int kSlots = kC == Dynamic ? 2 : 1;
  const int sj = kC == Dynamic ? p.blocks()[j].size : kC;
  using Vec =
      Eigen::Matrix<double, kC, 1, 0, kC == Dynamic ? kMaxBlock : kC, 1>;
  using TMat =
      Eigen::Matrix<double, kC, 2, 0, kC == Dynamic ? kMaxBlock : kC, 2>;
  using BlockMap = Map<
      Eigen::Matrix<double, kC, kC, RowMajor, kC == Dynamic ? kMaxBlock : kC,
                    kC == Dynamic ? kMaxBlock : kC>,
      0, OuterStride<>>;
  Map<Vec> rhs(pass.out.rhs + p.blocks()[j].offset, sj);
  Map<Vec> gc(pass.out.gradient + p.blocks()[j].offset, sj);
  Map<Vec> diag_u(pass.out.diag_u + p.blocks()[j].offset, sj);

  for (int64_t e = begin; e < end; ++e) {
    // A row's entries jump through the observations: fetch those of a few
    // entries ahead (their point's observations, and P) while this one is
    // worked on.
    if (e + kPrefetchAhead < end) {
      const int64_t ahead =
          static_cast<int64_t>(p.row_entry(e + kPrefetchAhead) >> 1);
      const NativeObservation& oa = obs[ahead];
      const char* first =
          reinterpret_cast<const char*>(p.values(obs[p.point_begin(oa.point)]));
      // (To the end of the last observation's values, counted at BAL's
      // size: a larger block's tail is left to the hardware prefetcher.)
      const char* last = reinterpret_cast<const char*>(
          p.values(obs[p.point_begin(oa.point + 1) - 1]) +
          kBalObservationValues);
      for (const char* c = first; c < last; c += kCacheLineBytes) {
        __builtin_prefetch(c);
      }
      __builtin_prefetch(&pq[kPValues * ahead]);
      __builtin_prefetch(&obs[p.point_begin(oa.point)]);
    }
    const uint64_t entry = p.row_entry(e);
    const int64_t x = static_cast<int64_t>(entry >> 1);
    const NativeObservation& ox = obs[x];
    const double* vx = p.values(ox);
    const JacMap<kC> ja(SlotJacobian(vx, ox, entry & 1), 2, sj);
    const Map<const Eigen::Vector2d> r(vx);
    if (pass.with_gradient) {
      gc.noalias() += ja.transpose() * r;
      diag_u += ja.colwise().squaredNorm().transpose();
    }
    if (!ox.point_variable) {
      rhs.noalias() -= ja.transpose() * r;
      for (int s = 0; s < kSlots; ++s) {
        const int k = ox.block[s];
        if (k < j || pos[k] < 0) continue;
        const int sk = kC == Dynamic ? ox.size[s] : kC;
        const JacMap<kC> jb(SlotJacobian(vx, ox, s), 2, sk);
        BlockMap blk(out + pos[k], sj, sk, OuterStride<>(width));
        blk.noalias() += ja.transpose().lazyProduct(jb);
      }
      continue;
    }
    const double* px = &pq[kPValues * x];
    rhs.noalias() +=
        ja.transpose() * (Map<const Eigen::Vector2d>(px + kQOffset) - r);
    const int64_t y_begin = p.point_begin(ox.point);
    const int64_t y_end = p.point_begin(ox.point + 1);
    for (int64_t y = y_begin; y < y_end; ++y) {
      const NativeObservation& oy = obs[y];
      const double* vy = p.values(oy);
      const double* q = PointJacobian(vy, oy);
      // N = [y == x] I - P_x J_py^T (2x2).
      const double n00 =
          (y == x) - (px[0] * q[0] + px[1] * q[1] + px[2] * q[2]);
      const double n01 = -(px[0] * q[3] + px[1] * q[4] + px[2] * q[5]);
      const double n10 = -(px[3] * q[0] + px[4] * q[1] + px[5] * q[2]);
      const double n11 =
          (y == x) - (px[3] * q[3] + px[4] * q[4] + px[5] * q[5]);
      if constexpr (kC == 9) {
        const int k = oy.block[0];
        if (k < j || pos[k] < 0) continue;
        const double n[4] = {n00, n01, n10, n11};
        AddJtNJ9(out + pos[k], width, SlotJacobian(vx, ox, 0), n,
                 SlotJacobian(vy, oy, 0));
        continue;
      }
      TMat t(sj, 2);
      t.col(0) = ja.row(0).transpose() * n00 + ja.row(1).transpose() * n10;
      t.col(1) = ja.row(0).transpose() * n01 + ja.row(1).transpose() * n11;
      for (int s = 0; s < kSlots; ++s) {
        const int k = oy.block[s];
        if (k < j || pos[k] < 0) continue;
        const int sk = kC == Dynamic ? oy.size[s] : kC;
        const JacMap<kC> jb(SlotJacobian(vy, oy, s), 2, sk);
        BlockMap blk(out + pos[k], sj, sk, OuterStride<>(width));
        blk.noalias() += t.lazyProduct(jb);
      }
    }
  }
}

// Rows are formed in groups (tasks), each group walking the points tile by
// tile so that the observations of a tile, read by every row of the group
// that sees them, stay in cache. A row's terms are still summed in
// observation order, whatever the grouping or the thread.
template <typename Setup, typename Body, typename Finish>
void SchurFormer::WalkRowsByTiles(ThreadPool& pool, const Setup& setup,
                                  const Body& body,
                                  const Finish& finish) const {
  const NativeProblem& p = problem_;
  const std::vector<std::vector<int>>& groups = schedule_.groups();
  const std::vector<uint64_t>& tile_obs = schedule_.tile_begin();
  pool.ParallelFor(static_cast<int64_t>(groups.size()), [&](int64_t g) {
    const std::vector<int>& rows = groups[g];
    thread_local std::vector<int64_t> cursor;
    cursor.resize(rows.size());
    for (size_t r = 0; r < rows.size(); ++r) {
      cursor[r] = p.row_begin(rows[r]);
      setup(r, rows[r]);
    }
    for (size_t t = 0; t + 1 < tile_obs.size(); ++t) {
      const uint64_t tile_end = tile_obs[t + 1];
      for (size_t r = 0; r < rows.size(); ++r) {
        const int j = rows[r];
        int64_t end = cursor[r];
        while (end < p.row_begin(j + 1) && (p.row_entry(end) >> 1) < tile_end) {
          ++end;
        }
        if (end == cursor[r]) continue;
        body(r, j, cursor[r], end);
        cursor[r] = end;
      }
    }
    for (size_t r = 0; r < rows.size(); ++r) finish(r, rows[r]);
  });
}

template <int kC>
void SchurFormer::FormRows(const Pass& pass, ThreadPool& pool) {
  const NativeProblem& p = problem_;
  const SchurPattern& s = pattern_;
  const int nb = static_cast<int>(p.blocks().size());
  const int64_t n_red = p.reduced_size();
  std::fill(pass.out.rhs, pass.out.rhs + n_red, 0.0);
  if (pass.with_gradient) {
    std::fill(pass.out.gradient, pass.out.gradient + n_red, 0.0);
    std::fill(pass.out.diag_u, pass.out.diag_u + n_red, 0.0);
  }
  // Per thread, one block-to-offset map per row of a group.
  thread_local std::vector<int32_t> pos;
  const size_t need =
      static_cast<size_t>(2 * SchurSchedule::kRowsPerGroup) * nb;
  auto setup = [&](size_t r, int j) {
    if (pos.size() < need) pos.assign(need, -1);
    int32_t* row_pos = pos.data() + r * nb;
    const int sj = p.blocks()[j].size;
    if (pass.form_s) {
      for (size_t n = 0; n < s.row_cols(j).size(); ++n) {
        row_pos[s.row_cols(j)[n]] = s.col_offset(j, static_cast<int>(n));
      }
      std::fill(pass.out.s + s.row_base(j),
                pass.out.s + s.row_base(j) +
                    static_cast<int64_t>(sj) * s.row_width(j),
                0.0);
    } else {
      row_pos[j] = 0;
      std::fill(pass.out.s + s.diagonal_base(j),
                pass.out.s + s.diagonal_base(j) + sj * sj, 0.0);
    }
  };
  auto body = [&](size_t r, int j, int64_t begin, int64_t end) {
    if (pass.form_s) {
      FormRowRange<kC>(pass, j, begin, end, pass.out.s + s.row_base(j),
                       s.row_width(j), pos.data() + r * nb);
    } else {
      FormRowRange<kC>(pass, j, begin, end, pass.out.s + s.diagonal_base(j),
                       p.blocks()[j].size, pos.data() + r * nb);
    }
  };
  auto finish = [&](size_t r, int j) {
    int32_t* row_pos = pos.data() + r * nb;
    if (pass.form_s) {
      for (int k : s.row_cols(j)) row_pos[k] = -1;
    } else {
      row_pos[j] = -1;
    }
  };
  WalkRowsByTiles(pool, setup, body, finish);
}

// Forms S point by point: partition q of the points sums into its own copy
// of the strips (and right-hand side, gradient, diagonal), reading each
// observation's values once, in storage order; the copies are then added
// in partition order. The partitions are fixed (not one per thread), so
// the sums are the same for any thread count.
template <int kC>
void SchurFormer::FormByPoints(const Pass& pass, ThreadPool& pool) {
  constexpr int kPartitions = SchurSchedule::kPartitions;
  const NativeProblem& p = problem_;
  const SchurPattern& pattern = pattern_;
  const auto& obs = p.observations();
  const double* pq = pass.p;
  const bool form_s = pass.form_s;
  const bool with_gradient = pass.with_gradient;
  constexpr int kSlots = kC == Dynamic ? 2 : 1;
  const int64_t s_size =
      form_s ? pattern.num_values() : pattern.num_diagonal_values();
  const int64_t n_red = p.reduced_size();
  // Per partition: S copy, rhs, gc, diag(U).
  const int64_t stride = s_size + 3 * n_red;
  partition_values_.resize(kPartitions * stride);
  pool.ParallelFor(kPartitions, [&](int64_t part) {
    double* base = partition_values_.data() + part * stride;
    std::fill(base, base + stride, 0.0);
    double* s_copy = base;
    double* rhs = base + s_size;
    double* gc = rhs + n_red;
    double* du = gc + n_red;
    std::vector<SharedTerm> shared;  // the point's slot-1 blocks
    for (int i = schedule_.partition_begin(static_cast<int>(part));
         i < schedule_.partition_begin(static_cast<int>(part) + 1); ++i) {
      const bool variable = p.point_variable(i);
      const int64_t y_begin = p.point_begin(i);
      const int64_t y_end = p.point_begin(i + 1);
      // Slot 1's blocks (intrinsics, numbered after every pose) are shared
      // by the observations of one camera. With N_xy = d_xy I - A_x C_y
      // (A_x: the row of P of observation x, C_y: the point Jacobian of
      // y), sum over y of N_xy J_b(y) is J_b(x) - A_x W_k, where W_k = sum
      // over y of C_y J_b(y) is one 3 x sk matrix per block and point: the
      // intrinsics' share of S costs O(observations) a point instead of a
      // block update per pair of observations. With one camera for a whole
      // folder that share was two thirds of forming S (bonsai, 292
      // images: 85 ms a formation against 31 ms with the intrinsics held).
      shared.clear();
      if constexpr (kC == Dynamic) {
        for (int64_t y = y_begin; y < y_end; ++y) {
          const NativeObservation& oy = obs[y];
          const int k = oy.block[1];
          if (k < 0) continue;
          SharedTerm* term = nullptr;
          for (SharedTerm& t : shared) {
            if (t.block == k) term = &t;
          }
          if (term == nullptr) {
            shared.emplace_back();
            term = &shared.back();
            term->block = k;
            term->size = oy.size[1];
            std::fill(term->w, term->w + 3 * term->size, 0.0);
          }
          if (!variable) continue;
          const double* vy = p.values(oy);
          const double* q = PointJacobian(vy, oy);
          const double* jb = SlotJacobian(vy, oy, 1);
          const int sk = term->size;
          for (int r = 0; r < 3; ++r) {
            for (int c = 0; c < sk; ++c) {
              term->w[r * sk + c] += q[r] * jb[c] + q[3 + r] * jb[sk + c];
            }
          }
        }
      }
      for (int64_t x = y_begin; x < y_end; ++x) {
        const NativeObservation& ox = obs[x];
        const double* vx = p.values(ox);
        const double* px = &pq[kPValues * x];
        const double* ja[kSlots] = {};
        int sj[kSlots] = {};
        for (int a = 0; a < kSlots; ++a) {
          const int j = ox.block[a];
          if (j < 0) continue;
          sj[a] = kC == Dynamic ? ox.size[a] : kC;
          ja[a] = SlotJacobian(vx, ox, a);
          const int oj = p.blocks()[j].offset;
          // Right-hand side -g + J^T q, gradient and diagonal.
          const double q0 = variable ? px[kQOffset] - vx[0] : -vx[0];
          const double q1 = variable ? px[kQOffset + 1] - vx[1] : -vx[1];
          for (int c = 0; c < sj[a]; ++c) {
            rhs[oj + c] += ja[a][c] * q0 + ja[a][sj[a] + c] * q1;
          }
          if (with_gradient) {
            for (int c = 0; c < sj[a]; ++c) {
              const double g0 = ja[a][c], g1 = ja[a][sj[a] + c];
              gc[oj + c] += g0 * vx[0] + g1 * vx[1];
              du[oj + c] += g0 * g0 + g1 * g1;
            }
          }
        }
        // Block (j, k) is stored for k >= j (only k == j without S).
        auto stored = [form_s](int j, int k) {
          return j >= 0 && k >= j && (form_s || k == j);
        };
        auto block_of = [&](int j, int k, int sj_, int sk, int* width) {
          *width = form_s ? sk : sj_;
          return s_copy + (form_s ? schedule_.block_offset(j, k)
                                  : pattern.diagonal_base(j));
        };
        const int64_t y0 = variable ? y_begin : x;
        const int64_t y1 = variable ? y_end : x + 1;
        for (int64_t y = y0; y < y1; ++y) {
          const NativeObservation& oy = obs[y];
          // (Slot 1 of y is the shared terms' in the mixed case.)
          constexpr int kPairSlots = kC == Dynamic ? 1 : kSlots;
          bool wanted = false;
          for (int a = 0; a < kSlots; ++a) {
            for (int b = 0; b < kPairSlots; ++b) {
              wanted = wanted || stored(ox.block[a], oy.block[b]);
            }
          }
          if (!wanted) continue;
          const double* vy = p.values(oy);
          double n[4] = {1.0 * (y == x), 0.0, 0.0, 1.0 * (y == x)};
          if (variable) {
            const double* q = PointJacobian(vy, oy);
            n[0] -= px[0] * q[0] + px[1] * q[1] + px[2] * q[2];
            n[1] -= px[0] * q[3] + px[1] * q[4] + px[2] * q[5];
            n[2] -= px[3] * q[0] + px[4] * q[1] + px[5] * q[2];
            n[3] -= px[3] * q[3] + px[4] * q[4] + px[5] * q[5];
          }
          for (int b = 0; b < kPairSlots; ++b) {
            const int k = oy.block[b];
            if (k < 0) continue;
            const double* jb = SlotJacobian(vy, oy, b);
            const int sk = kC == Dynamic ? oy.size[b] : kC;
            for (int a = 0; a < kSlots; ++a) {
              const int j = ox.block[a];
              if (!stored(j, k)) continue;
              int width;
              double* blk = block_of(j, k, sj[a], sk, &width);
              if constexpr (kC == 9) {
                AddJtNJ9(blk, width, ja[a], n, jb);
              } else if (sj[a] == 6 && sk == 6) {
                // Pose against pose: nearly every pair of a folder whose
                // intrinsics are blocks of their own (bonsai: 28% of its
                // global mapping in the general loop below).
                AddJtNJ6(blk, width, ja[a], n, jb);
              } else {
                const double* jaa = ja[a];
                const int sja = sj[a];
                for (int r = 0; r < sja; ++r) {
                  const double t0 = jaa[r] * n[0] + jaa[sja + r] * n[2];
                  const double t1 = jaa[r] * n[1] + jaa[sja + r] * n[3];
                  double* row = blk + static_cast<int64_t>(r) * width;
                  for (int c = 0; c < sk; ++c) {
                    row[c] += t0 * jb[c] + t1 * jb[sk + c];
                  }
                }
              }
            }
          }
        }
        // S_jk += J_a^T T, T = sum over y of N_xy J_b(y) = J_b(x) (if x
        // has block k) - A_x W_k, for the shared blocks.
        for (const SharedTerm& term : shared) {
          const int sk = term.size;
          bool any = false;
          for (int a = 0; a < kSlots; ++a)
            any = any || stored(ox.block[a], term.block);
          if (!any) continue;
          double t[2 * kMaxBlock];
          for (int c = 0; c < 2 * sk; ++c) t[c] = 0;
          if (ox.block[1] == term.block) {
            const double* jx = SlotJacobian(vx, ox, 1);
            for (int c = 0; c < 2 * sk; ++c) t[c] = jx[c];
          }
          if (variable) {
            for (int c = 0; c < sk; ++c) {
              const double w0 = term.w[c], w1 = term.w[sk + c];
              const double w2 = term.w[2 * sk + c];
              t[c] -= px[0] * w0 + px[1] * w1 + px[2] * w2;
              t[sk + c] -= px[3] * w0 + px[4] * w1 + px[5] * w2;
            }
          }
          for (int a = 0; a < kSlots; ++a) {
            const int j = ox.block[a];
            if (!stored(j, term.block)) continue;
            int width;
            double* blk = block_of(j, term.block, sj[a], sk, &width);
            const double* jaa = ja[a];
            for (int r = 0; r < sj[a]; ++r) {
              double* row = blk + static_cast<int64_t>(r) * width;
              for (int c = 0; c < sk; ++c) {
                row[c] += jaa[r] * t[c] + jaa[sj[a] + r] * t[sk + c];
              }
            }
          }
        }
      }
    }
  });
  // Sum the copies in partition order.
  double* s_out = pass.out.s;
  const int64_t total = stride;
  const int64_t chunk = kValuesPerSumTask;
  const int64_t tasks = (total + chunk - 1) / chunk;
  pool.ParallelFor(tasks, [&](int64_t t) {
    const int64_t begin = t * chunk;
    const int64_t end = std::min(total, begin + chunk);
    for (int64_t v = begin; v < end; ++v) {
      double sum = 0;
      for (int part = 0; part < kPartitions; ++part) {
        sum += partition_values_[part * stride + v];
      }
      if (v < s_size) {
        s_out[form_s ? schedule_.copy_to_s(v) : v] = sum;
      } else if (v < s_size + n_red) {
        pass.out.rhs[v - s_size] = sum;
      } else if (v < s_size + 2 * n_red) {
        if (with_gradient) pass.out.gradient[v - s_size - n_red] = sum;
      } else if (with_gradient) {
        pass.out.diag_u[v - s_size - 2 * n_red] = sum;
      }
    }
  });
}

}  // namespace vantage::internal
