#include "ba/problem/pose_block_inverse.h"

#include <Eigen/Cholesky>
#include <Eigen/Eigenvalues>
#include <Eigen/QR>
#include <optional>

#include "ba/problem/bundle_adjustment_options.h"
#include "ba/problem/gauge_null_space.h"
#include "ba/problem/selected_inversion.h"

namespace vantage::internal {

namespace {

// Eigenvalues of S below this share of the largest are taken as zero: the
// free gauge's seven null directions, which are zero but for round-off.
// The sparse path holds its pivots to the same share of the largest
// diagonal entry, so that a problem with more null directions than the
// gauge's goes to the dense pseudo-inverse, as before.
constexpr double kNullEigenvalue = 1e-10;

// The gauge directions must be null to this share of |S| (Frobenius);
// they are exactly null analytically, so only round-off remains.
constexpr double kNullResidual = 1e-8;

// Below this many columns the dense inverse is used. Measured (release,
// synthetic streets, free gauge): the sparse path is already faster at 60
// columns (0.19 against 0.28 ms) and the gap widens with the size (240
// columns: 1.6 against 17 ms; 600: 3.1 against 143 ms), since dense grows
// as the cube of the columns and sparse about linearly for a street. So
// dense only serves the smallest problems, where both take well under a
// millisecond, and as the fallback.
constexpr int kDenseBelowColumns = 60;

// With the gauge held, the dense path is used as well when S is at least
// kDenseMinBlockFill full: the simplicial factorisation and selected
// inversion would do the dense work entry by entry. Measured on bonsai
// (292 images round one object, 69% of S's blocks nonzero, 1,755
// columns): the covariance step, S's assembly included, 4.2 s sparse
// against 1.1 s dense. But only up to this many columns: the dense path holds
// S, its factor and L^-1, 3 n^2 doubles, 0.86 GB at 6,000 columns (1,000
// images) and 3.5 GB at 12,000; beyond it the sparse path's memory follows the
// factor's fill instead.
constexpr int kDenseMaxColumns = 6000;

// Moore-Penrose inverse, for a gauge left free (seven null directions).
Eigen::MatrixXd PseudoInverse(const Eigen::MatrixXd& s) {
  Eigen::SelfAdjointEigenSolver<Eigen::MatrixXd> eig(s);
  const Eigen::VectorXd& values = eig.eigenvalues();
  const double cutoff = values.cwiseAbs().maxCoeff() * kNullEigenvalue;
  Eigen::VectorXd inv = Eigen::VectorXd::Zero(values.size());
  for (int i = 0; i < values.size(); ++i) {
    if (values[i] > cutoff) inv[i] = 1.0 / values[i];
  }
  return eig.eigenvectors() * inv.asDiagonal() * eig.eigenvectors().transpose();
}

std::vector<Eigen::MatrixXd> DenseBlocks(const CovarianceColumns& columns,
                                         const BlockSymmetricMatrix& s) {
  const int n_c = columns.size;
  const Eigen::MatrixXd dense = s.ToDense();
  std::vector<Eigen::MatrixXd> blocks(columns.pose_offset.size());
  if (n_c == 0) return blocks;
  Eigen::LLT<Eigen::MatrixXd> llt(dense);
  if (llt.info() == Eigen::Success && columns.any_pose_held) {
    // S = L L^T, so S^-1 = L^-T L^-1 and its diagonal block over columns
    // b is (L^-1)_b^T (L^-1)_b, with (L^-1)_b the columns b of L^-1: zero
    // above the block (L^-1 is lower triangular), and below it the
    // solution of the trailing triangle of L against the block's unit
    // columns. That is n^3 / 3 multiply-adds in all, where a triangular
    // solve against the whole identity does n^3. The blocks are solved a
    // panel of kPanelColumns at a time (the columns above a block inside
    // its panel come out zero): one solve of 6 right-hand sides runs at a
    // fraction of the speed of a wide one, whose products are the blocked
    // matrix kernels' (bonsai, 1,747 columns: 0.15 -> 0.11 s; the
    // trailing triangle is read once a panel instead of once a camera).
    constexpr int kPanelColumns = 96;
    const auto& factor = llt.matrixLLT();
    // Pose columns come in pose order (MakeCovarianceColumns).
    auto end_of = [&columns](size_t k) {
      return columns.pose_offset[k] +
             static_cast<int>(columns.pose_ambient[k].size());
    };
    for (size_t i = 0; i < blocks.size();) {
      if (columns.pose_offset[i] < 0) {
        ++i;
        continue;
      }
      const int start = columns.pose_offset[i];
      int end = end_of(i);
      size_t next = i + 1;  // the panel's blocks: [i, next)
      for (; next < blocks.size(); ++next) {
        if (columns.pose_offset[next] < 0) continue;
        if (end_of(next) - start > kPanelColumns) break;
        end = end_of(next);
      }
      const int rows = n_c - start;
      Eigen::MatrixXd panel = Eigen::MatrixXd::Identity(rows, end - start);
      factor.bottomRightCorner(rows, rows)
          .triangularView<Eigen::Lower>()
          .solveInPlace(panel);
      for (size_t k = i; k < next; ++k) {
        if (columns.pose_offset[k] < 0) continue;
        const int offset = columns.pose_offset[k] - start;
        const int size = static_cast<int>(columns.pose_ambient[k].size());
        blocks[k] = panel.middleCols(offset, size).transpose() *
                    panel.middleCols(offset, size);
      }
      i = next;
    }
    return blocks;
  }
  const Eigen::MatrixXd cov = PseudoInverse(dense);
  for (size_t i = 0; i < blocks.size(); ++i) {
    const int offset = columns.pose_offset[i];
    const int size = static_cast<int>(columns.pose_ambient[i].size());
    if (offset >= 0) blocks[i] = cov.block(offset, offset, size, size);
  }
  return blocks;
}

// Gauge held: S is positive definite, and its pose blocks of S^-1 are
// entries of the selected inverse.
std::optional<std::vector<Eigen::MatrixXd>> SparseFixedGauge(
    const CovarianceColumns& columns, const BlockSymmetricMatrix& s) {
  // As the dense LLT: any positive pivot is accepted.
  const SelectedInverse inv(s.ToSparseLower(), 0.0);
  if (!inv.ok()) return std::nullopt;
  std::vector<Eigen::MatrixXd> blocks(columns.pose_offset.size());
  for (size_t i = 0; i < blocks.size(); ++i) {
    const int offset = columns.pose_offset[i];
    const int size = static_cast<int>(columns.pose_ambient[i].size());
    if (offset < 0) continue;
    blocks[i].resize(size, size);
    for (int a = 0; a < size; ++a) {
      for (int b = 0; b < size; ++b) {
        blocks[i](a, b) = inv.Entry(offset + a, offset + b);
      }
    }
  }
  return blocks;
}

// Gauge free: S has the seven null directions N (orthonormal). Holding
// seven coordinates K where N's rows are best conditioned leaves S_r (S
// without K) positive definite; G = S_r^-1 padded with zeros on K is then a
// generalised inverse of S (S G S = S), and with P = I - N N^T, the
// projector onto S's range, S^+ = P G P (Baarda's S-transformation to the
// minimum-norm gauge). Its diagonal blocks need G's (selected inversion)
// and M = G N, N^T M (seven solves):
//   (S^+)_bb = G_bb - N_b M_b^T - M_b N_b^T + N_b (N^T M) N_b^T.
// Unlike (S + N N^T)^-1 - N N^T, which is exact too, nothing dense of size
// n is ever formed.
std::optional<std::vector<Eigen::MatrixXd>> SparseFreeGauge(
    const BaLayout& layout, const CovarianceColumns& columns,
    const BlockSymmetricMatrix& s) {
  const int n = columns.size;
  const Eigen::SparseMatrix<double> lower = s.ToSparseLower();
  const Eigen::MatrixXd null = GaugeNullSpace(layout, columns);
  const Eigen::MatrixXd sn = lower.selfadjointView<Eigen::Lower>() * null;
  const double s_norm = std::sqrt(
      std::max(0.0, 2 * lower.squaredNorm() - lower.diagonal().squaredNorm()));
  if (n <= 7 || !(sn.norm() <= kNullResidual * s_norm)) return std::nullopt;

  // The seven coordinates to hold: a column-pivoted QR of N^T picks the
  // best-conditioned rows of N, so that S_r is as well posed as can be.
  Eigen::ColPivHouseholderQR<Eigen::MatrixXd> qr(null.transpose());
  std::vector<int> reduced(n, 0);
  for (int k = 0; k < 7; ++k) reduced[qr.colsPermutation().indices()[k]] = -1;
  int n_r = 0;
  for (int c = 0; c < n; ++c) {
    if (reduced[c] == 0) reduced[c] = n_r++;
  }
  std::vector<Eigen::Triplet<double>> triplets;
  triplets.reserve(lower.nonZeros());
  for (int c = 0; c < lower.outerSize(); ++c) {
    for (Eigen::SparseMatrix<double>::InnerIterator it(lower, c); it; ++it) {
      const int r = reduced[it.row()], k = reduced[it.col()];
      if (r >= 0 && k >= 0) triplets.emplace_back(r, k, it.value());
    }
  }
  Eigen::SparseMatrix<double> lower_r(n_r, n_r);
  lower_r.setFromTriplets(triplets.begin(), triplets.end());
  const SelectedInverse inv(lower_r, kNullEigenvalue);
  if (!inv.ok()) return std::nullopt;  // more null directions than seven

  Eigen::MatrixXd null_r(n_r, 7);
  for (int c = 0; c < n; ++c) {
    if (reduced[c] >= 0) null_r.row(reduced[c]) = null.row(c);
  }
  const Eigen::MatrixXd m_r = inv.Solve(null_r);
  const Eigen::MatrixXd ntm = null_r.transpose() * m_r;  // N^T G N

  std::vector<Eigen::MatrixXd> blocks(columns.pose_offset.size());
  for (size_t i = 0; i < blocks.size(); ++i) {
    const int offset = columns.pose_offset[i];
    const int size = static_cast<int>(columns.pose_ambient[i].size());
    if (offset < 0) continue;
    Eigen::MatrixXd g = Eigen::MatrixXd::Zero(size, size);
    Eigen::MatrixXd m = Eigen::MatrixXd::Zero(size, 7);
    for (int a = 0; a < size; ++a) {
      const int ra = reduced[offset + a];
      if (ra < 0) continue;
      m.row(a) = m_r.row(ra);
      for (int b = 0; b < size; ++b) {
        const int rb = reduced[offset + b];
        if (rb >= 0) g(a, b) = inv.Entry(ra, rb);
      }
    }
    const Eigen::MatrixXd nb = null.middleRows(offset, size);
    const Eigen::MatrixXd nm = nb * m.transpose();
    blocks[i] = g - nm - nm.transpose() + nb * ntm * nb.transpose();
  }
  return blocks;
}

}  // namespace

std::vector<Eigen::MatrixXd> PoseBlockInverse(const BaLayout& layout,
                                              const CovarianceColumns& columns,
                                              const BlockSymmetricMatrix& s,
                                              CovarianceSolver* solver) {
  if (*solver == CovarianceSolver::kAuto) {
    const bool dense =
        columns.size < kDenseBelowColumns ||
        (columns.any_pose_held && columns.size <= kDenseMaxColumns &&
         s.BlockFill() >= kDenseMinBlockFill);
    *solver = dense ? CovarianceSolver::kDense : CovarianceSolver::kSparse;
  }
  if (*solver == CovarianceSolver::kSparse && columns.size > 0) {
    std::optional<std::vector<Eigen::MatrixXd>> blocks =
        columns.any_pose_held ? SparseFixedGauge(columns, s)
                              : SparseFreeGauge(layout, columns, s);
    if (blocks) return *std::move(blocks);
  }
  *solver = CovarianceSolver::kDense;
  return DenseBlocks(columns, s);
}

}  // namespace vantage::internal
