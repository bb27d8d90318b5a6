// The dense solver: for few cameras, where S is small and mostly full.
#include <Eigen/Cholesky>
#include <Eigen/Core>

#include "ba/native/reduced_solver.h"

namespace vantage::internal {

namespace {

class DenseReducedSolver : public ReducedSolver {
 public:
  explicit DenseReducedSolver(const SchurSystem& system)
      : n_(system.problem().reduced_size()),
        a_(Eigen::MatrixXd::Zero(n_, n_)),  // blocks outside S's pattern
        llt_(n_),
        ldlt_(n_) {}

  bool needs_formed_s() const override { return true; }

  bool Solve(SchurSystem& system, ThreadPool& /*pool*/, double* x,
             int* iterations) override {
    *iterations = 1;
    const auto& blocks = system.problem().blocks();
    // The lower triangle: block (k, j) = (j, k)^T for k >= j.
    for (int j = 0; j < system.num_blocks(); ++j) {
      const double* strip = system.strip(j);
      const int width = system.row_width(j);
      const int oj = blocks[j].offset;
      const auto& cols = system.row_cols(j);
      for (size_t n = 0; n < cols.size(); ++n) {
        const int k = cols[n];
        const int ok = blocks[k].offset;
        const double* blk = strip + system.col_offset(j, n);
        for (int r = 0; r < blocks[j].size; ++r) {
          for (int c = 0; c < blocks[k].size; ++c) {
            a_(ok + c, oj + r) = blk[static_cast<int64_t>(r) * width + c];
          }
        }
      }
    }
    Eigen::Map<const Eigen::VectorXd> b(system.rhs().data(), n_);
    Eigen::Map<Eigen::VectorXd> out(x, n_);
    llt_.compute(a_);
    if (llt_.info() == Eigen::Success) {
      out = llt_.solve(b);
      return out.allFinite();
    }
    ldlt_.compute(a_);
    if (ldlt_.info() != Eigen::Success) return false;
    out = ldlt_.solve(b);
    return out.allFinite();
  }

 private:
  int n_;
  Eigen::MatrixXd a_;  // only the lower triangle is filled and read
  Eigen::LLT<Eigen::MatrixXd, Eigen::Lower> llt_;
  Eigen::LDLT<Eigen::MatrixXd, Eigen::Lower> ldlt_;
};

}  // namespace

std::unique_ptr<ReducedSolver> MakeDenseReducedSolver(
    const SchurSystem& system) {
  return std::make_unique<DenseReducedSolver>(system);
}

}  // namespace vantage::internal
