// Internal to ba/native: where an observation's Jacobian blocks sit among
// its values (native_problem.h: r (2) | J slot 0 (2 x s0) | J slot 1
// (2 x s1) | J point (2 x 3), row-major), and J_c d, the product of its
// camera-side blocks with a vector over the reduced system: the one
// product that back-substitution, the implicit S x and the reference step
// all need, so it is written once.
#pragma once

#include <Eigen/Core>

#include "ba/native/native_problem.h"

namespace vantage::internal {

// A point Jacobian (or P = J_p V*^-1) and a point's 3x3 blocks, row-major
// as they are stored.
using Mat23 = Eigen::Matrix<double, 2, 3, Eigen::RowMajor>;
using Mat33 = Eigen::Matrix<double, 3, 3, Eigen::RowMajor>;

// Values of a BAL observation (one 9-parameter camera block): r (2), J
// camera (2 x 9), J point (2 x 3). The memory and cache figures of the
// Schur passes count observations at this size.
constexpr int kBalObservationValues = 2 + 2 * 9 + 2 * 3;

// Offsets into an observation's values of its slot-s block Jacobian and of
// its point Jacobian.
inline int SlotJacobianOffset(const NativeObservation& o, int slot) {
  return 2 + (slot == 1 ? 2 * o.size[0] : 0);
}
inline int PointJacobianOffset(const NativeObservation& o) {
  return 2 + 2 * (o.size[0] + o.size[1]);
}

inline const double* SlotJacobian(const double* values,
                                  const NativeObservation& o, int slot) {
  return values + SlotJacobianOffset(o, slot);
}
inline const double* PointJacobian(const double* values,
                                   const NativeObservation& o) {
  return values + PointJacobianOffset(o);
}

// J_c d: observation o's camera-side Jacobian (its slots present) times
// `d`, a vector over the reduced system (block j at blocks()[j].offset).
inline Eigen::Vector2d CameraJacobianTimes(const NativeProblem& problem,
                                           const NativeObservation& o,
                                           const double* d) {
  const double* values = problem.values(o);
  Eigen::Vector2d e = Eigen::Vector2d::Zero();
  for (int s = 0; s < 2; ++s) {
    if (o.block[s] < 0) continue;
    const int size = o.size[s];
    const double* jac = SlotJacobian(values, o, s);
    const double* x = d + problem.blocks()[o.block[s]].offset;
    for (int k = 0; k < size; ++k) {
      e[0] += jac[k] * x[k];
      e[1] += jac[size + k] * x[k];
    }
  }
  return e;
}

}  // namespace vantage::internal
