// Internal to ba/: selected inversion of a sparse symmetric positive
// definite matrix. A = P^T L D L^T P (AMD ordering, Eigen's simplicial
// LDL^T); the entries of Z = A^-1 that lie in the pattern of L + L^T
// (which holds every nonzero of A, so every diagonal block) follow from
// Takahashi's recursion, from the last column back:
//   Z_ij = -sum_{k > j, L_kj != 0} Z_ik L_kj   (i > j, L_ij != 0)
//   Z_jj = 1 / d_j - sum_{k > j, L_kj != 0} Z_kj L_kj
// Each column reads only entries of Z in the pattern (the rows of a column
// of L form a clique of the filled graph), so the cost is that of the
// factorisation, far from the n^3 of a dense inverse.
#pragma once

#include <Eigen/Core>
#include <Eigen/SparseCholesky>
#include <Eigen/SparseCore>
#include <vector>

namespace vantage::internal {

class SelectedInverse {
 public:
  // `lower`: the lower triangle of A. ok() is false if A is not
  // numerically positive definite: a pivot below `min_pivot_ratio` of the
  // largest diagonal entry.
  SelectedInverse(const Eigen::SparseMatrix<double>& lower,
                  double min_pivot_ratio);

  bool ok() const { return ok_; }
  // (A^-1)_ij; (i, j) must lie in A's pattern (or that of its factor).
  double Entry(int i, int j) const;
  // A^-1 B, by the same factorisation.
  Eigen::MatrixXd Solve(const Eigen::MatrixXd& b) const;

 private:
  double FactorEntry(int row, int col) const;  // Z in permuted order

  Eigen::SimplicialLDLT<Eigen::SparseMatrix<double>, Eigen::Lower,
                        Eigen::AMDOrdering<int>>
      ldlt_;
  std::vector<int> perm_;  // A's index -> factor's
  std::vector<double> z_;  // Z beside L's strictly lower pattern
  std::vector<double> z_diag_;
  bool ok_ = false;
};

}  // namespace vantage::internal
