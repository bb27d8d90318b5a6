// The block pattern of a reduced camera system for problems on rays:
// one 3x3 block per pair of cameras that see a common point (and each
// camera with itself), lower triangle: global positioning's reduced
// camera system; and the slices of its block rows that share the work of
// summing it between threads.
#pragma once

#include <Eigen/Core>
#include <Eigen/Dense>
#include <Eigen/SparseCore>
#include <algorithm>
#include <cstdint>
#include <numeric>
#include <vector>

#include "pipeline/global/global_positioning.h"

namespace vantage::internal {

class CameraBlocks {
 public:
  CameraBlocks(size_t num_cameras,
               const std::vector<std::vector<size_t>>& rays_of_point,
               const std::vector<PositioningObservation>& rays,
               const std::vector<CameraDirection>& directions)
      : n_(num_cameras) {
    std::vector<std::vector<uint32_t>> neighbours(n_);
    for (uint32_t i = 0; i < n_; ++i) neighbours[i].push_back(i);
    for (const std::vector<size_t>& list : rays_of_point) {
      for (size_t a : list) {
        for (size_t b : list) {
          const uint32_t i = rays[a].camera, j = rays[b].camera;
          if (i > j) neighbours[i].push_back(j);  // lower triangle
        }
      }
    }
    for (const CameraDirection& d : directions) {
      neighbours[std::max(d.observer, d.target)].push_back(
          std::min(d.observer, d.target));
    }
    row_start_.assign(n_ + 1, 0);
    for (uint32_t i = 0; i < n_; ++i) {
      std::sort(neighbours[i].begin(), neighbours[i].end());
      neighbours[i].erase(
          std::unique(neighbours[i].begin(), neighbours[i].end()),
          neighbours[i].end());
      row_start_[i + 1] = row_start_[i] + neighbours[i].size();
      for (uint32_t j : neighbours[i]) columns_.push_back(j);
    }
    blocks_.resize(columns_.size());
  }

  // Index of block (i, j), i >= j.
  size_t Index(uint32_t i, uint32_t j) const {
    const auto begin = columns_.begin() + row_start_[i];
    const auto end = columns_.begin() + row_start_[i + 1];
    return static_cast<size_t>(std::lower_bound(begin, end, j) -
                               columns_.begin());
  }
  void Zero() {
    for (Eigen::Matrix3d& b : blocks_) b.setZero();
  }
  Eigen::Matrix3d& Block(size_t index) { return blocks_[index]; }
  size_t DiagonalIndex(uint32_t i) const { return Index(i, i); }

  // Share of the lower triangle's blocks that are nonzero.
  double Fill() const {
    const double n = static_cast<double>(n_);
    return n > 0 ? columns_.size() / (n * (n + 1) / 2) : 1.0;
  }

  // The lower triangle, dense (the upper left zero).
  Eigen::MatrixXd DenseLower() const {
    Eigen::MatrixXd m = Eigen::MatrixXd::Zero(3 * n_, 3 * n_);
    for (uint32_t i = 0; i < n_; ++i) {
      for (size_t k = row_start_[i]; k < row_start_[i + 1]; ++k) {
        m.block<3, 3>(3 * i, 3 * columns_[k]) = blocks_[k];
      }
    }
    return m;
  }

  Eigen::SparseMatrix<double> Matrix() const {
    std::vector<Eigen::Triplet<double>> t;
    t.reserve(blocks_.size() * 9);
    for (uint32_t i = 0; i < n_; ++i) {
      for (size_t k = row_start_[i]; k < row_start_[i + 1]; ++k) {
        const uint32_t j = columns_[k];
        for (int r = 0; r < 3; ++r) {
          for (int c = 0; c < 3; ++c) {
            if (i == j && c > r) continue;  // lower triangle only
            t.emplace_back(3 * i + r, 3 * j + c, blocks_[k](r, c));
          }
        }
      }
    }
    Eigen::SparseMatrix<double> m(3 * n_, 3 * n_);
    m.setFromTriplets(t.begin(), t.end());
    return m;
  }

 private:
  size_t n_;
  std::vector<size_t> row_start_;
  std::vector<uint32_t> columns_;
  std::vector<Eigen::Matrix3d> blocks_;
};

// Boundaries of `parts` contiguous slices of [0, work.size()) holding
// about equal shares of the summed work: slice t is [start[t],
// start[t + 1]), and start has parts + 1 entries.
inline std::vector<uint32_t> EqualWorkSlices(const std::vector<size_t>& work,
                                             int parts) {
  const double total =
      static_cast<double>(std::accumulate(work.begin(), work.end(), size_t{0}));
  std::vector<uint32_t> start(1, 0);
  size_t done = 0;
  for (uint32_t i = 0; i < work.size(); ++i) {
    done += work[i];
    const size_t slice = start.size();
    if (slice < static_cast<size_t>(parts) && done >= total * slice / parts) {
      start.push_back(i + 1);
    }
  }
  while (start.size() <= static_cast<size_t>(parts)) {
    start.push_back(static_cast<uint32_t>(work.size()));
  }
  return start;
}

}  // namespace vantage::internal
