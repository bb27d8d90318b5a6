// The sparse solver: CHOLMOD's supernodal Cholesky factorisation of S.
//
// The strips of a SchurSystem, read in order, are S's lower triangle in
// compressed-column form (column c = a row of a strip; the diagonal block's
// entries above the diagonal are there too, and CHOLMOD ignores them for a
// lower-stored symmetric matrix), so CHOLMOD reads our values in place. The
// pattern is fixed for a problem, so the fill-reducing ordering and the
// supernodal structure are computed once, by the first Solve.
#include <cholmod.h>

#include <cmath>
#include <cstring>
#include <vector>

#include "ba/native/reduced_solver.h"

namespace vantage::internal {

namespace {

class SparseReducedSolver : public ReducedSolver {
 public:
  explicit SparseReducedSolver(const SchurSystem& system) {
    cholmod_l_start(&common_);
    common_.supernodal = CHOLMOD_SUPERNODAL;
    common_.print = 0;
    common_.error_handler = nullptr;
    // The pattern: one compressed column per row of every strip.
    const auto& blocks = system.problem().blocks();
    const int64_t n = system.problem().reduced_size();
    col_ptr_.reserve(n + 1);
    col_ptr_.push_back(0);
    const SchurPattern& pattern = system.pattern();
    for (int j = 0; j < pattern.num_blocks(); ++j) {
      std::vector<SuiteSparse_long> rows;
      for (int k : pattern.row_cols(j)) {
        for (int c = 0; c < blocks[k].size; ++c) {
          rows.push_back(blocks[k].offset + c);
        }
      }
      for (int r = 0; r < blocks[j].size; ++r) {
        row_index_.insert(row_index_.end(), rows.begin(), rows.end());
        col_ptr_.push_back(static_cast<SuiteSparse_long>(row_index_.size()));
      }
    }
    std::memset(&a_, 0, sizeof(a_));
    a_.nrow = a_.ncol = n;
    a_.nzmax = row_index_.size();
    a_.p = col_ptr_.data();
    a_.i = row_index_.data();
    a_.stype = -1;  // symmetric, lower triangle stored
    a_.itype = CHOLMOD_LONG;
    a_.xtype = CHOLMOD_REAL;
    a_.dtype = CHOLMOD_DOUBLE;
    a_.sorted = 1;
    a_.packed = 1;
    std::memset(&b_, 0, sizeof(b_));
    b_.nrow = n;
    b_.ncol = 1;
    b_.nzmax = n;
    b_.d = n;
    b_.xtype = CHOLMOD_REAL;
    b_.dtype = CHOLMOD_DOUBLE;
  }

  ~SparseReducedSolver() override {
    if (factor_) cholmod_l_free_factor(&factor_, &common_);
    if (x_) cholmod_l_free_dense(&x_, &common_);
    if (y_) cholmod_l_free_dense(&y_, &common_);
    if (e_) cholmod_l_free_dense(&e_, &common_);
    cholmod_l_finish(&common_);
  }

  bool needs_formed_s() const override { return true; }

  bool Solve(SchurSystem& system, ThreadPool& /*pool*/, double* x,
             int* iterations) override {
    *iterations = 1;
    a_.x = const_cast<double*>(system.values().data());
    if (!factor_) {
      factor_ = cholmod_l_analyze(&a_, &common_);
      if (!factor_) return false;
    }
    if (!cholmod_l_factorize(&a_, factor_, &common_) ||
        common_.status != CHOLMOD_OK) {
      return false;
    }
    b_.x = const_cast<double*>(system.rhs().data());
    if (!cholmod_l_solve2(CHOLMOD_A, factor_, &b_, nullptr, &x_, nullptr, &y_,
                          &e_, &common_)) {
      return false;
    }
    const double* solution = static_cast<const double*>(x_->x);
    for (size_t i = 0; i < b_.nrow; ++i) {
      if (!std::isfinite(solution[i])) return false;
      x[i] = solution[i];
    }
    return true;
  }

 private:
  cholmod_common common_;
  cholmod_sparse a_;
  cholmod_dense b_;
  cholmod_factor* factor_ = nullptr;
  cholmod_dense* x_ = nullptr;  // solve2's reused workspaces
  cholmod_dense* y_ = nullptr;
  cholmod_dense* e_ = nullptr;
  std::vector<SuiteSparse_long> col_ptr_;
  std::vector<SuiteSparse_long> row_index_;
};

}  // namespace

std::unique_ptr<ReducedSolver> MakeSparseReducedSolver(
    const SchurSystem& system) {
  return std::make_unique<SparseReducedSolver>(system);
}

}  // namespace vantage::internal
