#include "ba/native/schur_system.h"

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
using JacMap = Map<const Eigen::Matrix<double, 2, kC, RowMajor, 2,
                                       kC == Dynamic ? 11 : kC>>;
// Largest reduced block: a pose with a RADIAL camera merged (6 + 5).
constexpr int kMaxBlock = 11;
// Rows per task when forming S: enough rows share a tile's observations
// to reuse them from cache, and enough tasks remain to balance 2 threads
// (16 rows: 4 tasks).
constexpr int kRowsPerGroup = 4;
// A tile's observations (values and P): about half a 1 MB L2 cache.
constexpr uint64_t kTileBytes = 512 * 1024;

// An observation's block Jacobian of slot s, and its point Jacobian.
inline const double* SlotJacobian(const double* v,
                                  const NativeObservation& o, int s) {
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
    if (in_group >= group_work || static_cast<int>(group.size()) >= 2 * kRowsPerGroup) {
      groups_.push_back(group);
      group.clear();
      in_group = 0;
    }
  }
  if (!group.empty()) groups_.push_back(group);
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

double SchurSystem::ComputeGradient(ThreadPool& pool) {
  const NativeProblem& p = *problem_;
  const auto& obs = p.observations();
  double max_abs = 0;
  // Points.
  pool.ParallelFor(p.num_point_chunks(), [&](int64_t c) {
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
    chunk_sum_[c] = chunk_max;
  });
  for (int c = 0; c < p.num_point_chunks(); ++c) {
    max_abs = std::max(max_abs, chunk_sum_[c]);
  }
  // Camera-side blocks.
  WalkRowsByTiles(
      pool,
      [&](size_t, int j) {
        const ReducedBlock& b = p.blocks()[j];
        std::fill(&gc_[b.offset], &gc_[b.offset] + b.size, 0.0);
        std::fill(&diag_c_[b.offset], &diag_c_[b.offset] + b.size, 0.0);
      },
      [&](size_t, int j, int64_t begin, int64_t end) {
        const ReducedBlock& b = p.blocks()[j];
        double* g = &gc_[b.offset];
        double* d = &diag_c_[b.offset];
        for (int64_t e = begin; e < end; ++e) {
          const uint64_t entry = p.row_entry(e);
          const NativeObservation& o = obs[entry >> 1];
          const double* val = p.values(o);
          const double* jac = SlotJacobian(val, o, entry & 1);
          for (int c = 0; c < b.size; ++c) {
            const double j0 = jac[c], j1 = jac[b.size + c];
            g[c] += j0 * val[0] + j1 * val[1];
            d[c] += j0 * j0 + j1 * j1;
          }
        }
      },
      [](size_t, int) {});
  for (double g : gc_) max_abs = std::max(max_abs, std::abs(g));
  return max_abs;
}

// S_jk += J_a^T N J_b for the row entries [begin, end) of block row j, and
// the row's right-hand side; `pos` maps block k to its offset in the strip
// row (-1: not formed).
template <int kC>
void SchurSystem::FormRowRange(int j, int64_t begin, int64_t end, double* out,
                               int width, const int32_t* pos) {
  const NativeProblem& p = *problem_;
  const auto& obs = p.observations();
  // Fixed-size kernels have one slot (no observation uses slot 1).
  constexpr int kSlots = kC == Dynamic ? 2 : 1;
  const int sj = kC == Dynamic ? p.blocks()[j].size : kC;
  using Vec = Eigen::Matrix<double, kC, 1, 0, kC == Dynamic ? kMaxBlock : kC,
                            1>;
  using TMat = Eigen::Matrix<double, kC, 2, 0, kC == Dynamic ? kMaxBlock : kC,
                             2>;
  using BlockMap =
      Map<Eigen::Matrix<double, kC, kC, RowMajor,
                        kC == Dynamic ? kMaxBlock : kC,
                        kC == Dynamic ? kMaxBlock : kC>,
          0, OuterStride<>>;
  Map<Vec> rhs(&rhs_[p.blocks()[j].offset], sj);

  for (int64_t e = begin; e < end; ++e) {
    const uint64_t entry = p.row_entry(e);
    const int64_t x = static_cast<int64_t>(entry >> 1);
    const NativeObservation& ox = obs[x];
    const double* vx = p.values(ox);
    const JacMap<kC> ja(SlotJacobian(vx, ox, entry & 1), 2, sj);
    const Map<const Eigen::Vector2d> r(vx);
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
    rhs.noalias() +=
        ja.transpose() * (Map<const Eigen::Vector2d>(px + 6) - r);
    const int64_t y_begin = p.point_begin(ox.point);
    const int64_t y_end = p.point_begin(ox.point + 1);
    for (int64_t y = y_begin; y < y_end; ++y) {
      const NativeObservation& oy = obs[y];
      const double* vy = p.values(oy);
      const double* q = PointJacobian(vy, oy);
      // N = [y == x] I - P_x J_py^T (2x2).
      const double n00 = (y == x) - (px[0] * q[0] + px[1] * q[1] + px[2] * q[2]);
      const double n01 = -(px[0] * q[3] + px[1] * q[4] + px[2] * q[5]);
      const double n10 = -(px[3] * q[0] + px[4] * q[1] + px[5] * q[2]);
      const double n11 = (y == x) - (px[3] * q[3] + px[4] * q[4] + px[5] * q[5]);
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
        while (end < p.row_begin(j + 1) &&
               (p.row_entry(end) >> 1) < tile_end) {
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
  std::fill(rhs_.begin(), rhs_.end(), 0.0);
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
                       row_width_[j], pos.data() + r * nb);
    } else {
      FormRowRange<kC>(j, begin, end, diag_values_.data() + diag_base_[j],
                       p.blocks()[j].size, pos.data() + r * nb);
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

bool SchurSystem::Eliminate(const double* dc, const double* dp, bool form_s,
                            ThreadPool& pool) {
  const NativeProblem& p = *problem_;
  const auto& obs = p.observations();
  dc_.assign(dc, dc + p.reduced_size());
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
  switch (p.uniform_block_size()) {
    case 6:
      FormRows<6>(form_s, pool);
      break;
    case 9:
      FormRows<9>(form_s, pool);
      break;
    case 10:
      FormRows<10>(form_s, pool);
      break;
    default:
      FormRows<Dynamic>(form_s, pool);
      break;
  }
  formed_s_ = form_s;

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

void SchurSystem::BackSubstitute(const double* dc, double* dp,
                                 ThreadPool& pool) {
  const NativeProblem& p = *problem_;
  const auto& obs = p.observations();
  pool.ParallelFor(p.num_point_chunks(), [&](int64_t c) {
    for (int i = p.chunk_begin(c); i < p.chunk_begin(c + 1); ++i) {
      Map<Eigen::Vector3d> out(dp + 3 * i);
      if (!p.point_variable(i)) {
        out.setZero();
        continue;
      }
      Eigen::Vector3d t = Map<const Eigen::Vector3d>(&gp_[3 * i]);
      for (int64_t x = p.point_begin(i); x < p.point_begin(i + 1); ++x) {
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
        t.noalias() += Map<const Mat23>(PointJacobian(v, o)).transpose() * e;
      }
      out.noalias() = -Map<const Mat33>(&v_inv_[9 * i]) * t;
    }
  });
}

double SchurSystem::ModelCostChange(const double* dc, const double* dp,
                                    ThreadPool& pool) {
  const NativeProblem& p = *problem_;
  const auto& obs = p.observations();
  pool.ParallelFor(p.num_point_chunks(), [&](int64_t c) {
    double jd2 = 0, gd = 0;
    for (int i = p.chunk_begin(c); i < p.chunk_begin(c + 1); ++i) {
      const Map<const Eigen::Vector3d> d_point(dp + 3 * i);
      if (p.point_variable(i)) {
        gd += Map<const Eigen::Vector3d>(&gp_[3 * i]).dot(d_point);
      }
      for (int64_t x = p.point_begin(i); x < p.point_begin(i + 1); ++x) {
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
        if (o.point_variable) {
          e.noalias() += Map<const Mat23>(PointJacobian(v, o)) * d_point;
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
    for (int c = 0; c < b.size; ++c) out[c] += dc_[b.offset + c] * x[b.offset + c];
    for (int c : b.held) out[c] = x[b.offset + c];
  });
}

}  // namespace vantage::internal
