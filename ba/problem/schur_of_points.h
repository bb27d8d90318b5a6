// Internal to ba/: the reduced camera system S = H_cc - sum_points H_cp
// H_pp^-1 H_pc over the covariance columns (ba/problem/pose_covariance.h),
// stored block-sparse: one dense block per pair of camera-side blocks (pose
// or intrinsics) that share a point. Each point is eliminated on its own
// small dense system, then scattered block by block, so assembly costs
// what the dense accumulation cost and memory grows with the view graph's
// edges, not with the square of the images. Both backends feed it residual
// rows, so they share the elimination.
#pragma once

#include <Eigen/Core>
#include <Eigen/SparseCore>
#include <cstdint>
#include <unordered_map>
#include <utility>
#include <vector>

namespace vantage::internal {

struct CovarianceColumns;

// Symmetric S by blocks: only blocks (a, b) with a >= b are stored, each
// dense and column-major.
class BlockSymmetricMatrix {
 public:
  explicit BlockSymmetricMatrix(const CovarianceColumns& columns);

  int size() const { return size_; }
  int num_blocks() const { return static_cast<int>(block_start_.size()); }
  int block_start(int b) const { return block_start_[b]; }
  int block_size(int b) const { return block_size_[b]; }
  int block_of(int column) const { return block_of_[column]; }
  // Storage of block (a, b), a >= b, created zero on first use.
  double* Block(int a, int b);
  // Share of the num_blocks (num_blocks + 1) / 2 blocks of the lower
  // triangle (with the diagonal) that are stored: 1 when every pair of
  // cameras shares a point (an object photographed all round).
  double BlockFill() const;

  Eigen::MatrixXd ToDense() const;
  // Lower triangle (with the diagonal), as the sparse factorisations read.
  Eigen::SparseMatrix<double> ToSparseLower() const;

 private:
  int size_ = 0;
  std::vector<int> block_start_, block_size_, block_of_;
  std::unordered_map<uint64_t, int64_t> offset_;  // (a << 32 | b) -> values_
  std::vector<double> values_;
};

// Feeds S one point at a time: its residual rows (camera entries by
// column, and the row of the point Jacobian), then EndPoint eliminates it.
// Rows that touch no point form a "point" of their own with no point part.
class SchurOfPoints {
 public:
  explicit SchurOfPoints(const CovarianceColumns& columns);

  // `point_row` (3 values) may be null: the row does not move the point.
  void AddRow(const std::vector<std::pair<int, double>>& camera,
              const double* point_row);
  // Adds the point's rows to S, eliminating the point if it is variable and
  // constrained (H_pp invertible), else only its H_cc.
  void EndPoint(bool point_variable);

  const BlockSymmetricMatrix& matrix() const { return s_; }

 private:
  BlockSymmetricMatrix s_;
  std::vector<int> local_of_;   // column -> index in the current point
  std::vector<int> local_col_;  // and back
  // The current point's rows: camera entries (local index, value) of row r
  // in entries_[row_begin_[r], row_begin_[r + 1]), and its point row.
  std::vector<std::pair<int, double>> entries_;
  std::vector<int> row_begin_{0};
  std::vector<Eigen::Vector3d> point_row_;
};

}  // namespace vantage::internal
