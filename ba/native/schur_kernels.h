// Internal to ba/native: the innermost update of the Schur complement,
//   S_jk += J_a^T N J_b   (J_a, J_b: 2 x n row-major, N: 2 x 2 row-major),
// for the 9-column blocks of BAL cameras and the 6-column blocks of poses
// (a folder whose intrinsics are a block of their own): AVX2 with FMA where the
// CPU has them (chosen once at start-up), plain loops elsewhere. The result is
// the same on every run of one machine, for any thread count, though an AVX2
// machine and an older one round differently.
#pragma once

#include <cstdint>

namespace vantage::internal {

void AddJtNJ9(double* block, int64_t stride, const double* ja, const double* n,
              const double* jb);
void AddJtNJ6(double* block, int64_t stride, const double* ja, const double* n,
              const double* jb);

}  // namespace vantage::internal
