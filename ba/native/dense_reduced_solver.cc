// The dense solver: for few cameras, where S is small and mostly full.
#include <Eigen/Cholesky>
#include <Eigen/Core>

#include "ba/native/dense_cholesky.h"
#include "ba/native/reduced_solver.h"

namespace vantage::internal {

namespace {

class DenseReducedSolver : public ReducedSolver {
 public:
  explicit DenseReducedSolver(const SchurSystem& system)
      : n_(system.problem().reduced_size()),
        a_(n_, n_),
        cholesky_(n_),
        ldlt_(n_) {}

  bool needs_formed_s() const override { return true; }

  bool Solve(SchurSystem& system, ThreadPool& pool, double* x,
             int* iterations) override {
    *iterations = 1;
    CopyLowerTriangle(system);
    Eigen::Map<Eigen::VectorXd> out(x, n_);
    out = Eigen::Map<const Eigen::VectorXd>(system.rhs().data(), n_);
    if (cholesky_.Factor(a_.data(), pool)) {
      cholesky_.Solve(a_.data(), x);
      return out.allFinite();
    }
    // A pivot that is not positive: S is (numerically) singular or
    // indefinite; LDLT, as before, on S copied again (Factor overwrote it).
    CopyLowerTriangle(system);
    ldlt_.compute(a_);
    if (ldlt_.info() != Eigen::Success) return false;
    out = ldlt_.solve(out.eval());
    return out.allFinite();
  }

 private:
  // The lower triangle: block (k, j) = (j, k)^T for k >= j, zero outside
  // S's pattern. The zeros are written again every time: the previous
  // factor filled blocks outside the pattern (two cameras that share no
  // point but a third camera), and S must not inherit them.
  void CopyLowerTriangle(const SchurSystem& system) {
    a_.triangularView<Eigen::Lower>().setZero();
    const auto& blocks = system.problem().blocks();
    const SchurPattern& pattern = system.pattern();
    for (int j = 0; j < pattern.num_blocks(); ++j) {
      const double* strip = system.strip(j);
      const int width = pattern.row_width(j);
      const int oj = blocks[j].offset;
      const auto& cols = pattern.row_cols(j);
      for (size_t n = 0; n < cols.size(); ++n) {
        const int k = cols[n];
        const int ok = blocks[k].offset;
        const double* blk = strip + pattern.col_offset(j, static_cast<int>(n));
        for (int r = 0; r < blocks[j].size; ++r) {
          for (int c = 0; c < blocks[k].size; ++c) {
            a_(ok + c, oj + r) = blk[static_cast<int64_t>(r) * width + c];
          }
        }
      }
    }
  }

  int n_;
  Eigen::MatrixXd a_;  // only the lower triangle is filled and read
  DenseCholesky cholesky_;
  Eigen::LDLT<Eigen::MatrixXd, Eigen::Lower> ldlt_;
};

}  // namespace

std::unique_ptr<ReducedSolver> MakeDenseReducedSolver(
    const SchurSystem& system) {
  return std::make_unique<DenseReducedSolver>(system);
}

}  // namespace vantage::internal
