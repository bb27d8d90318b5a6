#include "ba/native/schur_system.h"

#include "ba/native/schur_kernels.h"

#include <Eigen/Core>
#include <Eigen/LU>
#include <algorithm>
#include <cmath>
#include <numeric>

namespace vantage::internal {

namespace {

using Eigen::Dynamic;
using Eigen::Map;
using Eigen::OuterStride;
using Eigen::RowMajor;
using Mat23 = Eigen::Matrix<double, 2, 3, RowMajor>;
using Mat33 = Eigen::Matrix<double, 3, 3, RowMajor>;

template <int kC>
using JacMap = Map<
    const Eigen::Matrix<double, 2, kC, RowMajor, 2, kC == Dynamic ? 11 : kC>>;
// Largest reduced block: a pose with a RADIAL camera merged (6 + 5).
constexpr int kMaxBlock = 11;
// Rows per task when forming S: enough rows share a tile's observations
// to reuse them from cache, and enough tasks remain to balance 2 threads
// (16 rows: 4 tasks).
constexpr int kRowsPerGroup = 4;
// Point partitions forming S by points, each into its own copy: fixed (not
// one per thread) for determinism; 4 keep 2 threads busy on a shared
// machine.
constexpr int kPartitions = 4;
// The copies' memory at most: beyond it (thousands of cameras), S is
// formed by rows, which needs no copy.
constexpr int64_t kMaxPartitionBytes = int64_t{256} << 20;
// Row entries ahead whose data FormRowRange prefetches: about the memory
// latency (~100 ns) over the work of one entry (~20-40 ns).
constexpr int64_t kPrefetchAhead = 4;
// A tile's observations (values and P): about half a 1 MB L2 cache.
constexpr uint64_t kTileBytes = 512 * 1024;

// An observation's block Jacobian of slot s, and its point Jacobian.
inline const double* SlotJacobian(const double* v, const NativeObservation& o,
                                  int s) {
  return v + 2 + (s == 1 ? 2 * o.size[0] : 0);
}
inline const double* PointJacobian(const double* v,
                                   const NativeObservation& o) {
  return v + 2 + 2 * (o.size[0] + o.size[1]);
}

}  // namespace

SchurSystem::SchurSystem(const NativeProblem* problem) : problem_(problem) {
  const NativeProblem& p = *problem_;
  const int num_blocks = static_cast<int>(p.blocks().size());
  const int num_points = p.num_points();
  v_.assign(9 * num_points, 0.0);
  v_inv_.assign(9 * num_points, 0.0);
  gp_.assign(3 * num_points, 0.0);
  diag_p_.assign(3 * num_points, 0.0);
  gc_.assign(p.reduced_size(), 0.0);
  diag_c_.assign(p.reduced_size(), 0.0);
  rhs_.assign(p.reduced_size(), 0.0);
  p_.assign(8 * p.num_observations(), 0.0);
  point_t_.assign(3 * num_points, 0.0);
  chunk_sum_.assign(p.num_point_chunks(), 0.0);
  chunk_max_.assign(p.num_point_chunks(), 0.0);
  chunk_sum2_.assign(p.num_point_chunks(), 0.0);

  // The pattern of S: block (j, k), k >= j, wherever an observation of
  // block j and one of block k see the same variable point, or one
  // observation touches both.
  std::vector<int> mark(num_blocks, -1);
  std::vector<double> work(num_blocks, 0.0);
  row_cols_.resize(num_blocks);
  row_koff_.resize(num_blocks);
  row_width_.assign(num_blocks, 0);
  row_base_.assign(num_blocks, 0);
  diag_base_.assign(num_blocks, 0);
  const auto& obs = p.observations();
  int64_t diag_total = 0;
  for (int j = 0; j < num_blocks; ++j) {
    std::vector<int>& cols = row_cols_[j];
    auto add = [&](int k) {
      if (k >= j && mark[k] != j) {
        mark[k] = j;
        cols.push_back(k);
      }
    };
    add(j);
    const int sj = p.blocks()[j].size;
    for (int64_t e = p.row_begin(j); e < p.row_begin(j + 1); ++e) {
      const NativeObservation& ox = obs[p.row_entry(e) >> 1];
      if (!ox.point_variable) {
        for (int b = 0; b < 2; ++b) {
          if (ox.block[b] >= 0) add(ox.block[b]);
        }
        work[j] += 1;
        continue;
      }
      const int64_t begin = p.point_begin(ox.point);
      const int64_t end = p.point_begin(ox.point + 1);
      for (int64_t y = begin; y < end; ++y) {
        for (int b = 0; b < 2; ++b) {
          const int k = obs[y].block[b];
          if (k < 0) continue;
          add(k);
          if (k >= j) form_flops_ += 2.0 * sj * (obs[y].size[b] + 2) + 12;
        }
      }
      work[j] += static_cast<double>(end - begin);
    }
    std::sort(cols.begin(), cols.end());
    int width = 0;
    for (int k : cols) {
      row_koff_[j].push_back(width);
      width += p.blocks()[k].size;
    }
    row_width_[j] = width;
    row_base_[j] = s_values_;
    s_values_ += static_cast<int64_t>(sj) * width;
    num_s_blocks_ += static_cast<int64_t>(cols.size());
    diag_base_[j] = diag_total;
    diag_total += static_cast<int64_t>(sj) * sj;
  }
  row_order_.resize(num_blocks);
  for (int j = 0; j < num_blocks; ++j) row_order_[j] = j;
  std::stable_sort(row_order_.begin(), row_order_.end(),
                   [&](int a, int b) { return work[a] > work[b]; });
  // Groups of rows of about equal work, taken from the heaviest down, and
  // tiles of points whose observations' values fit in a cache.
  const double total_work = std::accumulate(work.begin(), work.end(), 0.0);
  const double group_work =
      std::max(1.0, total_work / std::max(1, num_blocks / kRowsPerGroup));
  std::vector<int> group;
  double in_group = 0;
  for (int j : row_order_) {
    group.push_back(j);
    in_group += work[j];
    if (in_group >= group_work ||
        static_cast<int>(group.size()) >= 2 * kRowsPerGroup) {
      groups_.push_back(group);
      group.clear();
      in_group = 0;
    }
  }
  if (!group.empty()) groups_.push_back(group);
  diag_total_ = diag_total;
  // Point by point when the partitions' copies of S are small (see
  // kMaxPartitionBytes); the block offset table is then nb^2 entries.
  if (kPartitions * (s_values_ + 3 * p.reduced_size()) * 8 <=
      kMaxPartitionBytes) {
    block_offset_.assign(static_cast<size_t>(num_blocks) * num_blocks, -1);
    for (int j = 0; j < num_blocks; ++j) {
      for (size_t n = 0; n < row_cols_[j].size(); ++n) {
        block_offset_[static_cast<size_t>(j) * num_blocks + row_cols_[j][n]] =
            row_koff_[j][n];
      }
    }
    partition_begin_.push_back(0);
    const int64_t per = (p.num_observations() + kPartitions - 1) / kPartitions;
    for (int i = 0, part = 1; i < num_points && part < kPartitions; ++i) {
      if (p.point_begin(i + 1) >= per * part) {
        partition_begin_.push_back(i + 1);
        ++part;
      }
    }
    while (static_cast<int>(partition_begin_.size()) <= kPartitions) {
      partition_begin_.push_back(num_points);
    }
  }
  tile_obs_.push_back(0);
  uint64_t tile_bytes = 0;
  for (int i = 0; i < num_points; ++i) {
    const int64_t n = p.point_begin(i + 1) - p.point_begin(i);
    tile_bytes += 8 * static_cast<uint64_t>(n) * 34;  // values and P
    if (tile_bytes >= kTileBytes) {
      tile_obs_.push_back(p.point_begin(i + 1));
      tile_bytes = 0;
    }
  }
  if (tile_obs_.back() != static_cast<uint64_t>(p.num_observations())) {
    tile_obs_.push_back(p.num_observations());
  }
}

double SchurSystem::implicit_product_flops() const {
  const NativeProblem& p = *problem_;
  double flops = 0;
  for (const NativeObservation& o : p.observations()) {
    flops += 2.0 * 2 * (o.size[0] + o.size[1]) * 2 + 2.0 * 12 + 18;
  }
  return flops;
}

double SchurSystem::camera_gradient_max() const {
  double max_abs = 0;
  for (double g : gc_) max_abs = std::max(max_abs, std::abs(g));
  return max_abs;
}

void SchurSystem::ComputePointGradient(int c) {
  const NativeProblem& p = *problem_;
  const auto& obs = p.observations();
  double chunk_max = 0;
  for (int i = p.chunk_begin(c); i < p.chunk_begin(c + 1); ++i) {
    if (!p.point_variable(i)) continue;
    Mat33 v = Mat33::Zero();
    Eigen::Vector3d g = Eigen::Vector3d::Zero();
    for (int64_t x = p.point_begin(i); x < p.point_begin(i + 1); ++x) {
      const double* val = p.values(obs[x]);
      const Map<const Mat23> jp(PointJacobian(val, obs[x]));
      const Map<const Eigen::Vector2d> r(val);
      v.noalias() += jp.transpose() * jp;
      g.noalias() += jp.transpose() * r;
    }
    Map<Mat33>{&v_[9 * i]} = v;
    Map<Eigen::Vector3d>{&gp_[3 * i]} = g;
    Map<Eigen::Vector3d>{&diag_p_[3 * i]} = v.diagonal();
    chunk_max = std::max(chunk_max, g.cwiseAbs().maxCoeff());
  }
  chunk_max_[c] = chunk_max;
}

double SchurSystem::PointGradientMax() {
  camera_gradient_stale_ = true;
  double max_abs = 0;
  for (double m : chunk_max_) max_abs = std::max(max_abs, m);
  return max_abs;
}

double SchurSystem::ComputeGradient(ThreadPool& pool) {
  pool.ParallelFor(problem_->num_point_chunks(), [&](int64_t c) {
    ComputePointGradient(static_cast<int>(c));
  });
  return PointGradientMax();
}

// S_jk += J_a^T N J_b for the row entries [begin, end) of block row j, and
// the row's right-hand side; `pos` maps block k to its offset in the strip
// row (-1: not formed).
template <int kC>
void SchurSystem::FormRowRange(int j, int64_t begin, int64_t end, double* out,
                               int width, const int32_t* pos,
                               bool with_gradient) {
  const NativeProblem& p = *problem_;
  const auto& obs = p.observations();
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
  Map<Vec> rhs(&rhs_[p.blocks()[j].offset], sj);
  Map<Vec> gc(&gc_[p.blocks()[j].offset], sj);
  Map<Vec> diag_u(&diag_c_[p.blocks()[j].offset], sj);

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
      const char* last = reinterpret_cast<const char*>(
          p.values(obs[p.point_begin(oa.point + 1) - 1]) + 26);
      for (const char* c = first; c < last; c += 64) __builtin_prefetch(c);
      __builtin_prefetch(&p_[8 * ahead]);
      __builtin_prefetch(&obs[p.point_begin(oa.point)]);
    }
    const uint64_t entry = p.row_entry(e);
    const int64_t x = static_cast<int64_t>(entry >> 1);
    const NativeObservation& ox = obs[x];
    const double* vx = p.values(ox);
    const JacMap<kC> ja(SlotJacobian(vx, ox, entry & 1), 2, sj);
    const Map<const Eigen::Vector2d> r(vx);
    if (with_gradient) {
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
    const double* px = &p_[8 * x];
    rhs.noalias() += ja.transpose() * (Map<const Eigen::Vector2d>(px + 6) - r);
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
void SchurSystem::WalkRowsByTiles(ThreadPool& pool, const Setup& setup,
                                  const Body& body,
                                  const Finish& finish) const {
  const NativeProblem& p = *problem_;
  pool.ParallelFor(static_cast<int64_t>(groups_.size()), [&](int64_t g) {
    const std::vector<int>& rows = groups_[g];
    thread_local std::vector<int64_t> cursor;
    cursor.resize(rows.size());
    for (size_t r = 0; r < rows.size(); ++r) {
      cursor[r] = p.row_begin(rows[r]);
      setup(r, rows[r]);
    }
    for (size_t t = 0; t + 1 < tile_obs_.size(); ++t) {
      const uint64_t tile_end = tile_obs_[t + 1];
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
void SchurSystem::FormRows(bool form_s, ThreadPool& pool) {
  const NativeProblem& p = *problem_;
  const int nb = static_cast<int>(p.blocks().size());
  const bool with_gradient = camera_gradient_stale_;
  std::fill(rhs_.begin(), rhs_.end(), 0.0);
  if (with_gradient) {
    std::fill(gc_.begin(), gc_.end(), 0.0);
    std::fill(diag_c_.begin(), diag_c_.end(), 0.0);
  }
  // Per thread, one block-to-offset map per row of a group.
  thread_local std::vector<int32_t> pos;
  const size_t need = static_cast<size_t>(2 * kRowsPerGroup) * nb;
  auto setup = [&](size_t r, int j) {
    if (pos.size() < need) pos.assign(need, -1);
    int32_t* row_pos = pos.data() + r * nb;
    const int sj = p.blocks()[j].size;
    if (form_s) {
      for (size_t n = 0; n < row_cols_[j].size(); ++n) {
        row_pos[row_cols_[j][n]] = row_koff_[j][n];
      }
      std::fill(values_.begin() + row_base_[j],
                values_.begin() + row_base_[j] +
                    static_cast<int64_t>(sj) * row_width_[j],
                0.0);
    } else {
      row_pos[j] = 0;
      std::fill(diag_values_.begin() + diag_base_[j],
                diag_values_.begin() + diag_base_[j] + sj * sj, 0.0);
    }
  };
  auto body = [&](size_t r, int j, int64_t begin, int64_t end) {
    if (form_s) {
      FormRowRange<kC>(j, begin, end, values_.data() + row_base_[j],
                       row_width_[j], pos.data() + r * nb, with_gradient);
    } else {
      FormRowRange<kC>(j, begin, end, diag_values_.data() + diag_base_[j],
                       p.blocks()[j].size, pos.data() + r * nb, with_gradient);
    }
  };
  auto finish = [&](size_t r, int j) {
    int32_t* row_pos = pos.data() + r * nb;
    if (form_s) {
      for (int k : row_cols_[j]) row_pos[k] = -1;
    } else {
      row_pos[j] = -1;
    }
  };
  WalkRowsByTiles(pool, setup, body, finish);
}

// Forms S point by point: partition p of the points sums into its own copy
// of the strips (and right-hand side, gradient, diagonal), reading each
// observation's values once, in storage order; the copies are then added
// in partition order. The partitions are fixed (not one per thread), so
// the sums are the same for any thread count.
template <int kC>
void SchurSystem::FormByPoints(bool form_s, ThreadPool& pool) {
  const NativeProblem& p = *problem_;
  const auto& obs = p.observations();
  const int nb = static_cast<int>(p.blocks().size());
  const bool with_gradient = camera_gradient_stale_;
  constexpr int kSlots = kC == Dynamic ? 2 : 1;
  const int64_t s_size = form_s ? s_values_ : diag_total_;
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
    for (int i = partition_begin_[part]; i < partition_begin_[part + 1]; ++i) {
      const bool variable = p.point_variable(i);
      const int64_t y_begin = p.point_begin(i);
      const int64_t y_end = p.point_begin(i + 1);
      for (int64_t x = y_begin; x < y_end; ++x) {
        const NativeObservation& ox = obs[x];
        const double* vx = p.values(ox);
        const double* px = &p_[8 * x];
        for (int a = 0; a < kSlots; ++a) {
          const int j = ox.block[a];
          if (j < 0) continue;
          const int sj = kC == Dynamic ? ox.size[a] : kC;
          const int oj = p.blocks()[j].offset;
          const double* ja = SlotJacobian(vx, ox, a);
          // Right-hand side -g + J^T q, gradient and diagonal.
          const double q0 = variable ? px[6] - vx[0] : -vx[0];
          const double q1 = variable ? px[7] - vx[1] : -vx[1];
          for (int c = 0; c < sj; ++c) {
            rhs[oj + c] += ja[c] * q0 + ja[sj + c] * q1;
          }
          if (with_gradient) {
            for (int c = 0; c < sj; ++c) {
              gc[oj + c] += ja[c] * vx[0] + ja[sj + c] * vx[1];
              du[oj + c] += ja[c] * ja[c] + ja[sj + c] * ja[sj + c];
            }
          }
          const int64_t y0 = variable ? y_begin : x;
          const int64_t y1 = variable ? y_end : x + 1;
          for (int64_t y = y0; y < y1; ++y) {
            const NativeObservation& oy = obs[y];
            // Only blocks k >= j are stored (and only k == j without S).
            bool wanted = false;
            for (int b = 0; b < kSlots; ++b) {
              const int k = oy.block[b];
              wanted = wanted || (k >= j && (form_s || k == j));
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
            for (int b = 0; b < kSlots; ++b) {
              const int k = oy.block[b];
              if (k < j || (!form_s && k != j)) continue;
              double* blk;
              int width;
              if (form_s) {
                blk = s_copy + row_base_[j] + block_offset_[j * nb + k];
                width = row_width_[j];
              } else {
                blk = s_copy + diag_base_[j];
                width = sj;
              }
              const double* jb = SlotJacobian(vy, oy, b);
              if constexpr (kC == 9) {
                AddJtNJ9(blk, width, ja, n, jb);
              } else {
                const int sk = kC == Dynamic ? oy.size[b] : kC;
                for (int r = 0; r < sj; ++r) {
                  const double t0 = ja[r] * n[0] + ja[sj + r] * n[2];
                  const double t1 = ja[r] * n[1] + ja[sj + r] * n[3];
                  double* row = blk + static_cast<int64_t>(r) * width;
                  for (int c = 0; c < sk; ++c) {
                    row[c] += t0 * jb[c] + t1 * jb[sk + c];
                  }
                }
              }
            }
          }
        }
      }
    }
  });
  // Sum the copies in partition order.
  double* s_out = form_s ? values_.data() : diag_values_.data();
  const int64_t total = stride;
  const int64_t chunk = 1 << 14;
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
        s_out[v] = sum;
      } else if (v < s_size + n_red) {
        rhs_[v - s_size] = sum;
      } else if (v < s_size + 2 * n_red) {
        if (with_gradient) gc_[v - s_size - n_red] = sum;
      } else if (with_gradient) {
        diag_c_[v - s_size - 2 * n_red] = sum;
      }
    }
  });
}

bool SchurSystem::Eliminate(const double* dp,
                            const CameraDamping& camera_damping, bool form_s,
                            ThreadPool& pool) {
  const NativeProblem& p = *problem_;
  const auto& obs = p.observations();
  // Points: (V + Dp)^-1, then J_p (V + Dp)^-1 and its product with gp.
  pool.ParallelFor(p.num_point_chunks(), [&](int64_t c) {
    bool ok = true;
    for (int i = p.chunk_begin(c); i < p.chunk_begin(c + 1); ++i) {
      if (!p.point_variable(i)) continue;
      Mat33 v = Map<const Mat33>(&v_[9 * i]);
      v.diagonal() += Map<const Eigen::Vector3d>(dp + 3 * i);
      Mat33 inv;
      bool invertible = false;
      double det;
      v.computeInverseAndDetWithCheck(inv, det, invertible, 0.0);
      if (!invertible || !std::isfinite(det) || det <= 0) ok = false;
      Map<Mat33>{&v_inv_[9 * i]} = inv;
      const Map<const Eigen::Vector3d> g(&gp_[3 * i]);
      for (int64_t x = p.point_begin(i); x < p.point_begin(i + 1); ++x) {
        const Map<const Mat23> jp(PointJacobian(p.values(obs[x]), obs[x]));
        Map<Mat23> px(&p_[8 * x]);
        px.noalias() = jp * inv;
        Map<Eigen::Vector2d>{&p_[8 * x + 6]}.noalias() = px * g;
      }
    }
    chunk_sum_[c] = ok ? 1.0 : 0.0;
  });
  for (int c = 0; c < p.num_point_chunks(); ++c) {
    if (chunk_sum_[c] == 0.0) return false;
  }

  if (form_s && values_.size() != static_cast<size_t>(s_values_)) {
    values_.assign(s_values_, 0.0);
  }
  if (!form_s && diag_values_.empty()) {
    int64_t total = 0;
    for (const ReducedBlock& b : p.blocks()) total += b.size * b.size;
    diag_values_.assign(total, 0.0);
  }
  const bool by_points = !block_offset_.empty();
  switch (p.uniform_block_size()) {
    case 6:
      by_points ? FormByPoints<6>(form_s, pool) : FormRows<6>(form_s, pool);
      break;
    case 9:
      by_points ? FormByPoints<9>(form_s, pool) : FormRows<9>(form_s, pool);
      break;
    case 10:
      by_points ? FormByPoints<10>(form_s, pool) : FormRows<10>(form_s, pool);
      break;
    default:
      by_points ? FormByPoints<Dynamic>(form_s, pool)
                : FormRows<Dynamic>(form_s, pool);
      break;
  }
  formed_s_ = form_s;
  camera_gradient_stale_ = false;
  dc_.resize(p.reduced_size());
  camera_damping(diag_c_, dc_.data());
  const double* dc = dc_.data();

  // Damping on the diagonal; held coordinates get a unit pivot (their
  // rows and columns are zero, so their step is zero).
  for (int j = 0; j < static_cast<int>(p.blocks().size()); ++j) {
    const ReducedBlock& b = p.blocks()[j];
    int stride;
    double* d = const_cast<double*>(diagonal_block(j, &stride));
    for (int c = 0; c < b.size; ++c) d[c * stride + c] += dc[b.offset + c];
    for (int c : b.held) {
      d[c * stride + c] = 1.0;
      rhs_[b.offset + c] = 0.0;
    }
  }
  return true;
}

const double* SchurSystem::diagonal_block(int j, int* stride) const {
  if (formed_s_) {
    *stride = row_width_[j];
    return values_.data() + row_base_[j];
  }
  *stride = problem_->blocks()[j].size;
  return diag_values_.data() + diag_base_[j];
}

double SchurSystem::BackSubstitute(const double* dc, double* dp,
                                   ThreadPool& pool) {
  const NativeProblem& p = *problem_;
  const auto& obs = p.observations();
  pool.ParallelFor(p.num_point_chunks(), [&](int64_t c) {
    // J_c dc of each observation of a point, kept for its |J d|^2.
    thread_local std::vector<Eigen::Vector2d> camera_part;
    double jd2 = 0, gd = 0;
    for (int i = p.chunk_begin(c); i < p.chunk_begin(c + 1); ++i) {
      const int64_t begin = p.point_begin(i), end = p.point_begin(i + 1);
      camera_part.resize(end - begin);
      Eigen::Vector3d t = Map<const Eigen::Vector3d>(&gp_[3 * i]);
      for (int64_t x = begin; x < end; ++x) {
        const NativeObservation& o = obs[x];
        const double* v = p.values(o);
        Eigen::Vector2d e = Eigen::Vector2d::Zero();
        for (int s = 0; s < 2; ++s) {
          if (o.block[s] < 0) continue;
          const int size = o.size[s];
          const double* jac = SlotJacobian(v, o, s);
          const double* d = dc + p.blocks()[o.block[s]].offset;
          for (int k = 0; k < size; ++k) {
            e[0] += jac[k] * d[k];
            e[1] += jac[size + k] * d[k];
          }
        }
        camera_part[x - begin] = e;
        if (o.point_variable) {
          t.noalias() += Map<const Mat23>(PointJacobian(v, o)).transpose() * e;
        }
      }
      Map<Eigen::Vector3d> out(dp + 3 * i);
      if (!p.point_variable(i)) {
        out.setZero();
      } else {
        out.noalias() = -Map<const Mat33>(&v_inv_[9 * i]) * t;
        gd += Map<const Eigen::Vector3d>(&gp_[3 * i]).dot(out);
      }
      for (int64_t x = begin; x < end; ++x) {
        Eigen::Vector2d e = camera_part[x - begin];
        if (obs[x].point_variable) {
          e.noalias() +=
              Map<const Mat23>(PointJacobian(p.values(obs[x]), obs[x])) * out;
        }
        jd2 += e.squaredNorm();
      }
    }
    chunk_sum_[c] = jd2;
    chunk_sum2_[c] = gd;
  });
  double jd2 = 0, gd = 0;
  for (int c = 0; c < p.num_point_chunks(); ++c) {
    jd2 += chunk_sum_[c];
    gd += chunk_sum2_[c];
  }
  for (int i = 0; i < p.reduced_size(); ++i) gd += gc_[i] * dc[i];
  return -(gd + 0.5 * jd2);
}

void SchurSystem::MultiplyExplicit(const double* x, double* y) const {
  const NativeProblem& p = *problem_;
  std::fill(y, y + p.reduced_size(), 0.0);
  for (int j = 0; j < num_blocks(); ++j) {
    const int sj = p.blocks()[j].size;
    const int oj = p.blocks()[j].offset;
    const int width = row_width_[j];
    const double* strip_j = values_.data() + row_base_[j];
    for (size_t n = 0; n < row_cols_[j].size(); ++n) {
      const int k = row_cols_[j][n];
      const int sk = p.blocks()[k].size;
      const int ok = p.blocks()[k].offset;
      const double* blk = strip_j + row_koff_[j][n];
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

void SchurSystem::MultiplyImplicit(const double* x, double* y,
                                   ThreadPool& pool) {
  const NativeProblem& p = *problem_;
  const auto& obs = p.observations();
  // t_i = (V + Dp)^-1 sum_a J_pa^T (J_ca x): per point.
  pool.ParallelFor(p.num_point_chunks(), [&](int64_t c) {
    for (int i = p.chunk_begin(c); i < p.chunk_begin(c + 1); ++i) {
      Eigen::Vector3d t = Eigen::Vector3d::Zero();
      if (p.point_variable(i)) {
        for (int64_t a = p.point_begin(i); a < p.point_begin(i + 1); ++a) {
          const NativeObservation& o = obs[a];
          const double* v = p.values(o);
          Eigen::Vector2d e = Eigen::Vector2d::Zero();
          for (int s = 0; s < 2; ++s) {
            if (o.block[s] < 0) continue;
            const int size = o.size[s];
            const double* jac = SlotJacobian(v, o, s);
            const double* d = x + p.blocks()[o.block[s]].offset;
            for (int k = 0; k < size; ++k) {
              e[0] += jac[k] * d[k];
              e[1] += jac[size + k] * d[k];
            }
          }
          t.noalias() += Map<const Mat23>(PointJacobian(v, o)).transpose() * e;
        }
        t = Map<const Mat33>(&v_inv_[9 * i]) * t;
      }
      Map<Eigen::Vector3d>{&point_t_[3 * i]} = t;
    }
  });
  // y_j = sum_a J_ca^T (J_ca x_j + (slot partner) - J_pa t_i), per block.
  pool.ParallelFor(static_cast<int64_t>(p.blocks().size()), [&](int64_t t) {
    const int j = row_order_[t];
    const ReducedBlock& b = p.blocks()[j];
    double* out = y + b.offset;
    std::fill(out, out + b.size, 0.0);
    for (int64_t e = p.row_begin(j); e < p.row_begin(j + 1); ++e) {
      const uint64_t entry = p.row_entry(e);
      const NativeObservation& o = obs[entry >> 1];
      const double* v = p.values(o);
      Eigen::Vector2d u = Eigen::Vector2d::Zero();
      for (int s = 0; s < 2; ++s) {
        if (o.block[s] < 0) continue;
        const int size = o.size[s];
        const double* jac = SlotJacobian(v, o, s);
        const double* d = x + p.blocks()[o.block[s]].offset;
        for (int k = 0; k < size; ++k) {
          u[0] += jac[k] * d[k];
          u[1] += jac[size + k] * d[k];
        }
      }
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
      out[c] += dc_[b.offset + c] * x[b.offset + c];
    for (int c : b.held) out[c] = x[b.offset + c];
  });
}

}  // namespace vantage::internal
