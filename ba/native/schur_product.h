// Internal to ba/native: y = S x, for conjugate gradients on the reduced
// camera system (iterative_reduced_solver.cc), either from the strips S was
// formed into, or through the Jacobians without ever forming S:
//   S x = (U + Dc) x - W (V + Dp)^-1 W^T x
// per observation a of point i: J_ca^T (J_ca x - J_pa t_i), with
// t_i = (V + Dp)^-1 sum_a J_pa^T J_ca x. The implicit product costs a pass
// over the Jacobians per product, but no memory beyond 3 values per point.
#pragma once

#include <vector>

#include "ba/native/native_problem.h"
#include "ba/native/schur_system.h"
#include "ba/native/thread_pool.h"

namespace vantage::internal {

// y = S x from the strips (after Eliminate with form_s).
void MultiplyExplicit(const SchurSystem& system, const double* x, double* y);

// y = S x from the Jacobians (after Eliminate, with or without form_s).
class ImplicitSchurProduct {
 public:
  explicit ImplicitSchurProduct(const NativeProblem& problem);

  void Multiply(const SchurSystem& system, const double* x, double* y,
                ThreadPool& pool);

 private:
  std::vector<double> point_t_;  // t_i, 3 per point
};

// Floating-point work of one implicit product (what the iterative solver's
// choice between the two products weighs).
double ImplicitProductFlops(const NativeProblem& problem);

}  // namespace vantage::internal
