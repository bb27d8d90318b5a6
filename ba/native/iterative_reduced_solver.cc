// The iterative solver: preconditioned conjugate gradients on S.
#include <Eigen/Cholesky>
#include <Eigen/Core>
#include <cmath>
#include <vector>

#include "ba/native/reduced_solver.h"
#include "ba/native/schur_product.h"

namespace vantage::internal {

namespace {

// Ceres' forcing term for Levenberg-Marquardt (Solver::Options::eta): CG
// stops once an iteration lowers the quadratic model by less than eta/i of
// its value (Nash & Sofer's rule), an inexact step the LM loop corrects.
constexpr double kEta = 0.1;
// Ceres' default cap on CG iterations per step (max_linear_solver_iterations).
constexpr int kMaxIterations = 500;

class IterativeReducedSolver : public ReducedSolver {
 public:
  IterativeReducedSolver(const SchurSystem& system, bool explicit_s)
      : explicit_s_(explicit_s), implicit_(system.problem()) {
    const int n = system.problem().reduced_size();
    r_.resize(n), z_.resize(n), p_.resize(n), q_.resize(n);
    // Reserved, so the vector never moves an LLT: Eigen's LLT(size) leaves
    // its info unset until compute(), and moving it reads that (UBSan).
    preconditioner_.reserve(system.problem().blocks().size());
    scratch_.reserve(system.problem().blocks().size());
    for (const ReducedBlock& b : system.problem().blocks()) {
      preconditioner_.emplace_back(b.size);
      scratch_.emplace_back(b.size, b.size);
    }
  }

  bool needs_formed_s() const override { return explicit_s_; }

  bool Solve(SchurSystem& system, ThreadPool& pool, double* x_out,
             int* iterations) override {
    const auto& blocks = system.problem().blocks();
    const int n = system.problem().reduced_size();
    for (size_t j = 0; j < blocks.size(); ++j) {
      int stride;
      const double* d = system.diagonal_block(static_cast<int>(j), &stride);
      const int s = blocks[j].size;
      Eigen::MatrixXd& m = scratch_[j];
      for (int r = 0; r < s; ++r) {
        for (int c = 0; c < s; ++c) m(r, c) = d[r * stride + c];
      }
      preconditioner_[j].compute(m);
      if (preconditioner_[j].info() != Eigen::Success) return false;
    }
    auto multiply = [&](const Eigen::VectorXd& in, Eigen::VectorXd* out) {
      if (explicit_s_) {
        MultiplyExplicit(system, in.data(), out->data());
      } else {
        implicit_.Multiply(system, in.data(), out->data(), pool);
      }
    };
    auto precondition = [&](const Eigen::VectorXd& in, Eigen::VectorXd* out) {
      *out = in;
      for (size_t j = 0; j < blocks.size(); ++j) {
        auto segment = out->segment(blocks[j].offset, blocks[j].size);
        preconditioner_[j].matrixL().solveInPlace(segment);
        preconditioner_[j].matrixU().solveInPlace(segment);
      }
    };

    Eigen::Map<Eigen::VectorXd> x(x_out, n);
    const Eigen::Map<const Eigen::VectorXd> b(system.rhs().data(), n);
    x.setZero();
    r_ = b;
    double q0 = 0;  // the model -x.(b + r)/2 at x = 0
    double rho_prev = 1;
    *iterations = 0;
    for (int i = 1; i <= kMaxIterations; ++i) {
      precondition(r_, &z_);
      const double rho = r_.dot(z_);
      if (!std::isfinite(rho)) return false;
      if (rho == 0.0) break;  // exact solution
      if (i == 1) {
        p_ = z_;
      } else {
        p_ = z_ + (rho / rho_prev) * p_;
      }
      multiply(p_, &q_);
      const double pq = p_.dot(q_);
      if (!(pq > 0) || !std::isfinite(pq)) return i > 1;  // breakdown
      const double alpha = rho / pq;
      x += alpha * p_;
      r_ -= alpha * q_;
      rho_prev = rho;
      *iterations = i;
      const double q1 = -0.5 * x.dot(b + r_);
      if (i * (q1 - q0) / q1 < kEta) break;
      q0 = q1;
    }
    return x.allFinite();
  }

 private:
  bool explicit_s_;
  ImplicitSchurProduct implicit_;  // its scratch, used when !explicit_s_
  Eigen::VectorXd r_, z_, p_, q_;
  std::vector<Eigen::LLT<Eigen::MatrixXd>> preconditioner_;
  std::vector<Eigen::MatrixXd> scratch_;
};

}  // namespace

std::unique_ptr<ReducedSolver> MakeIterativeReducedSolver(
    const SchurSystem& system, bool explicit_s) {
  return std::make_unique<IterativeReducedSolver>(system, explicit_s);
}

}  // namespace vantage::internal
