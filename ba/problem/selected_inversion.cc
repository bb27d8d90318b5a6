#include "ba/problem/selected_inversion.h"

#include <algorithm>

namespace vantage::internal {

SelectedInverse::SelectedInverse(const Eigen::SparseMatrix<double>& lower,
                                 double min_pivot_ratio) {
  const int n = static_cast<int>(lower.rows());
  ldlt_.compute(lower);
  if (ldlt_.info() != Eigen::Success) return;
  const Eigen::VectorXd d = ldlt_.vectorD();
  const double largest = lower.diagonal().cwiseAbs().maxCoeff();
  if (n > 0 && d.minCoeff() <= min_pivot_ratio * largest) return;

  // Solve applies P first: (P b)[perm[i]] = b[i].
  perm_.resize(n);
  const auto& p = ldlt_.permutationP().indices();
  for (int i = 0; i < n; ++i) perm_[i] = p[i];

  // L strictly lower, column-major; the up-looking factorisation appends
  // each column's rows in increasing order, which the lookups rely on.
  const Eigen::SparseMatrix<double>& l = ldlt_.matrixL().nestedExpression();
  const int* outer = l.outerIndexPtr();
  const int* rows = l.innerIndexPtr();
  const double* lx = l.valuePtr();
  z_.assign(l.nonZeros(), 0.0);
  z_diag_.assign(n, 0.0);
  std::vector<double> acc;
  for (int j = n - 1; j >= 0; --j) {
    const int begin = outer[j], end = outer[j + 1];
    const int m = end - begin;
    acc.assign(m, 0.0);  // acc[a] = sum_k Z(r_a, r_k) L(r_k, j)
    for (int kb = 0; kb < m; ++kb) {
      const int rk = rows[begin + kb];
      const double l_kj = lx[begin + kb];
      acc[kb] += z_diag_[rk] * l_kj;
      // Rows r_a > r_k of column j all lie in column r_k: walk both.
      int q = outer[rk];
      const int q_end = outer[rk + 1];
      for (int a = kb + 1; a < m; ++a) {
        const int ra = rows[begin + a];
        while (q < q_end && rows[q] < ra) ++q;
        const double z_ak = z_[q];  // Z(r_a, r_k), r_a > r_k
        acc[a] += z_ak * l_kj;
        acc[kb] += z_ak * lx[begin + a];
      }
    }
    double diag = 1.0 / d[j];
    for (int a = 0; a < m; ++a) {
      z_[begin + a] = -acc[a];
      diag += acc[a] * lx[begin + a];
    }
    z_diag_[j] = diag;
  }
  ok_ = true;
}

double SelectedInverse::FactorEntry(int row, int col) const {
  if (row == col) return z_diag_[row];
  if (row < col) std::swap(row, col);
  const Eigen::SparseMatrix<double>& l = ldlt_.matrixL().nestedExpression();
  const int* rows = l.innerIndexPtr();
  const int* begin = rows + l.outerIndexPtr()[col];
  const int* end = rows + l.outerIndexPtr()[col + 1];
  const int* it = std::lower_bound(begin, end, row);
  return it != end && *it == row ? z_[it - rows] : 0.0;
}

double SelectedInverse::Entry(int i, int j) const {
  return FactorEntry(perm_[i], perm_[j]);
}

Eigen::MatrixXd SelectedInverse::Solve(const Eigen::MatrixXd& b) const {
  return ldlt_.solve(b);
}

}  // namespace vantage::internal
