#include "ba/native/reference_step.h"

#include <Eigen/SparseCholesky>
#include <Eigen/SparseCore>

#include "ba/native/observation_jacobian.h"

namespace vantage::internal {

std::optional<Eigen::VectorXd> ReferenceStep(const NativeProblem& p,
                                             const std::vector<double>& dc,
                                             const std::vector<double>& dp) {
  const int nc = p.reduced_size();
  const int n = nc + 3 * p.num_points();
  // J as triplets, two rows per observation, and r.
  std::vector<Eigen::Triplet<double>> jt;
  Eigen::VectorXd r(2 * p.num_observations());
  int64_t row = 0;
  for (const NativeObservation& o : p.observations()) {
    const double* v = p.values(o);
    r[row] = v[0], r[row + 1] = v[1];
    for (int s = 0; s < 2; ++s) {
      if (o.block[s] < 0) continue;
      const ReducedBlock& b = p.blocks()[o.block[s]];
      const double* jac = SlotJacobian(v, o, s);
      for (int k = 0; k < 2; ++k) {
        for (int c = 0; c < b.size; ++c) {
          jt.emplace_back(row + k, b.offset + c, jac[k * b.size + c]);
        }
      }
    }
    if (o.point_variable) {
      const double* jac = PointJacobian(v, o);
      for (int k = 0; k < 2; ++k) {
        for (int c = 0; c < 3; ++c) {
          jt.emplace_back(row + k, nc + 3 * o.point + c, jac[k * 3 + c]);
        }
      }
    }
    row += 2;
  }
  Eigen::SparseMatrix<double> j(row, n);
  j.setFromTriplets(jt.begin(), jt.end());
  Eigen::SparseMatrix<double> h = j.transpose() * j;
  for (int i = 0; i < nc; ++i) h.coeffRef(i, i) += dc[i];
  for (int i = 0; i < 3 * p.num_points(); ++i) {
    h.coeffRef(nc + i, nc + i) += dp[i];
  }
  for (const ReducedBlock& b : p.blocks()) {
    for (int c : b.held) h.coeffRef(b.offset + c, b.offset + c) = 1.0;
  }
  Eigen::SimplicialLLT<Eigen::SparseMatrix<double>> llt(h);
  if (llt.info() != Eigen::Success) return std::nullopt;
  const Eigen::VectorXd g = j.transpose() * r;
  return Eigen::VectorXd(llt.solve(-g));
}

}  // namespace vantage::internal
