#include "ba/problem/schur_of_points.h"

#include <Eigen/LU>
#include <algorithm>

#include "ba/problem/pose_covariance.h"

namespace vantage::internal {

BlockSymmetricMatrix::BlockSymmetricMatrix(const CovarianceColumns& columns)
    : size_(columns.size), block_of_(columns.size, -1) {
  auto add = [&](int offset, size_t size) {
    if (offset < 0 || size == 0) return;
    for (size_t c = 0; c < size; ++c) block_of_[offset + c] = num_blocks();
    block_start_.push_back(offset);
    block_size_.push_back(static_cast<int>(size));
  };
  for (size_t i = 0; i < columns.pose_offset.size(); ++i) {
    add(columns.pose_offset[i], columns.pose_ambient[i].size());
  }
  for (size_t i = 0; i < columns.intrinsics_offset.size(); ++i) {
    add(columns.intrinsics_offset[i], columns.intrinsics_ambient[i].size());
  }
}

double* BlockSymmetricMatrix::Block(int a, int b) {
  const uint64_t key =
      (static_cast<uint64_t>(a) << 32) | static_cast<uint32_t>(b);
  auto [it, inserted] = offset_.try_emplace(key, 0);
  if (inserted) {
    it->second = static_cast<int64_t>(values_.size());
    values_.resize(values_.size() + block_size_[a] * block_size_[b], 0.0);
  }
  return values_.data() + it->second;
}

double BlockSymmetricMatrix::BlockFill() const {
  const double n = num_blocks();
  return n > 0 ? static_cast<double>(offset_.size()) / (n * (n + 1) / 2) : 1.0;
}

Eigen::MatrixXd BlockSymmetricMatrix::ToDense() const {
  Eigen::MatrixXd s = Eigen::MatrixXd::Zero(size_, size_);
  for (const auto& [key, offset] : offset_) {
    const int a = static_cast<int>(key >> 32);
    const int b = static_cast<int>(key & 0xffffffffu);
    const Eigen::Map<const Eigen::MatrixXd> block(
        values_.data() + offset, block_size_[a], block_size_[b]);
    s.block(block_start_[a], block_start_[b], block_size_[a], block_size_[b]) =
        block;
    if (a != b) {
      s.block(block_start_[b], block_start_[a], block_size_[b],
              block_size_[a]) = block.transpose();
    }
  }
  return s;
}

Eigen::SparseMatrix<double> BlockSymmetricMatrix::ToSparseLower() const {
  std::vector<Eigen::Triplet<double>> triplets;
  triplets.reserve(values_.size());
  for (const auto& [key, offset] : offset_) {
    const int a = static_cast<int>(key >> 32);
    const int b = static_cast<int>(key & 0xffffffffu);
    const double* v = values_.data() + offset;
    for (int c = 0; c < block_size_[b]; ++c) {
      for (int r = 0; r < block_size_[a]; ++r) {
        if (a == b && r < c) continue;  // the upper half of a diagonal block
        triplets.emplace_back(block_start_[a] + r, block_start_[b] + c,
                              v[r + c * block_size_[a]]);
      }
    }
  }
  Eigen::SparseMatrix<double> s(size_, size_);
  s.setFromTriplets(triplets.begin(), triplets.end());
  return s;
}

SchurOfPoints::SchurOfPoints(const CovarianceColumns& columns)
    : s_(columns), local_of_(columns.size, -1) {}

void SchurOfPoints::AddRow(const std::vector<std::pair<int, double>>& camera,
                           const double* point_row) {
  for (const auto& [col, value] : camera) {
    int& local = local_of_[col];
    if (local < 0) {
      local = static_cast<int>(local_col_.size());
      local_col_.push_back(col);
    }
    entries_.emplace_back(local, value);
  }
  row_begin_.push_back(static_cast<int>(entries_.size()));
  point_row_.push_back(
      point_row ? Eigen::Vector3d(point_row[0], point_row[1], point_row[2])
                : Eigen::Vector3d::Zero());
}

void SchurOfPoints::EndPoint(bool point_variable) {
  const int m = static_cast<int>(local_col_.size());
  Eigen::MatrixXd h = Eigen::MatrixXd::Zero(m, m);
  Eigen::MatrixXd w = Eigen::MatrixXd::Zero(m, 3);
  Eigen::Matrix3d v = Eigen::Matrix3d::Zero();
  for (size_t r = 0; r + 1 < row_begin_.size(); ++r) {
    const Eigen::Vector3d& b = point_row_[r];
    v += b * b.transpose();
    for (int i = row_begin_[r]; i < row_begin_[r + 1]; ++i) {
      const auto [li, vi] = entries_[i];
      w.row(li) += vi * b.transpose();
      for (int j = row_begin_[r]; j < row_begin_[r + 1]; ++j) {
        h(li, entries_[j].first) += vi * entries_[j].second;
      }
    }
  }
  if (point_variable) {
    Eigen::FullPivLU<Eigen::Matrix3d> lu(v);
    // A point that constrains nothing is not eliminated (as before).
    if (lu.isInvertible()) h.noalias() -= w * lu.inverse() * w.transpose();
  }

  // Scatter by blocks: the point's columns grouped by the block they are in,
  // one block lookup per pair of blocks.
  std::vector<std::pair<int, int>> by_block;  // (block, local index)
  by_block.reserve(m);
  for (int l = 0; l < m; ++l)
    by_block.emplace_back(s_.block_of(local_col_[l]), l);
  std::sort(by_block.begin(), by_block.end());
  for (size_t ga = 0; ga < by_block.size();) {
    size_t ea = ga;
    while (ea < by_block.size() && by_block[ea].first == by_block[ga].first)
      ++ea;
    const int a = by_block[ga].first;
    for (size_t gb = 0; gb <= ga;) {
      size_t eb = gb;
      while (eb < by_block.size() && by_block[eb].first == by_block[gb].first)
        ++eb;
      const int b = by_block[gb].first;
      double* block = s_.Block(a, b);
      for (size_t j = gb; j < eb; ++j) {
        const int lj = by_block[j].second;
        const int c = local_col_[lj] - s_.block_start(b);
        for (size_t i = ga; i < ea; ++i) {
          const int li = by_block[i].second;
          const int r = local_col_[li] - s_.block_start(a);
          block[r + c * s_.block_size(a)] += h(li, lj);
        }
      }
      gb = eb;
    }
    ga = ea;
  }

  for (int col : local_col_) local_of_[col] = -1;
  local_col_.clear();
  entries_.clear();
  row_begin_.assign(1, 0);
  point_row_.clear();
}

}  // namespace vantage::internal
