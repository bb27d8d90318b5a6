// Internal to ba/native: solvers of the reduced camera system S dc = rhs
// that a SchurSystem has just formed (or, for PCG on the implicit S, can
// multiply by).
//  - dense:     S copied into a dense matrix, Eigen's LLT (LDLT if LLT
//               fails on a nearly singular S);
//  - sparse:    CHOLMOD's supernodal Cholesky of the strips in place,
//               symbolic analysis (fill-reducing ordering) once per problem;
//  - iterative: conjugate gradients preconditioned by the inverse diagonal
//               blocks of S (block Jacobi), stopped by Ceres' rule for LM
//               (the relative decrease of the quadratic model, eta = 0.1),
//               on the explicit S or on products through the Jacobians.
#pragma once

#include <memory>

#include "ba/native/schur_system.h"

namespace vantage::internal {

class ReducedSolver {
 public:
  virtual ~ReducedSolver() = default;
  // Whether Eliminate must form S (else only its diagonal blocks).
  virtual bool needs_formed_s() const = 0;
  // x = S^-1 rhs; false on a numerical failure (not positive definite).
  virtual bool Solve(SchurSystem& system, ThreadPool& pool, double* x,
                     int* iterations) = 0;
};

std::unique_ptr<ReducedSolver> MakeDenseReducedSolver(
    const SchurSystem& system);
std::unique_ptr<ReducedSolver> MakeSparseReducedSolver(
    const SchurSystem& system);
std::unique_ptr<ReducedSolver> MakeIterativeReducedSolver(
    const SchurSystem& system, bool explicit_s);

}  // namespace vantage::internal
