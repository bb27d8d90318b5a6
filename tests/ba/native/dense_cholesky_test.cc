// The blocked Cholesky of the dense reduced solver against Eigen's LLT, for
// both kernels, at sizes that leave partial blocks, tiles and tasks; and
// the same factor whatever the number of threads.
#include "ba/native/dense_cholesky.h"

#include <gtest/gtest.h>

#include <Eigen/Cholesky>
#include <Eigen/Core>
#include <cmath>
#include <cstring>
#include <iostream>
#include <limits>
#include <random>
#include <vector>

namespace vantage::internal {
namespace {

// B B^T / n + I: symmetric positive definite, condition number ~ 5 at any n
// (so 1e-10 relative leaves the error of either solve far below it), with
// the upper triangle poisoned by NaN to show it is never read.
Eigen::MatrixXd RandomSpd(int n, uint32_t seed) {
  std::mt19937 rng(seed);
  std::uniform_real_distribution<double> u(-1.0, 1.0);
  Eigen::MatrixXd b(n, n);
  for (int i = 0; i < b.size(); ++i) b.data()[i] = u(rng);
  Eigen::MatrixXd a = b * b.transpose() / n;
  a.diagonal().array() += 1.0;
  return a;
}

Eigen::MatrixXd WithNanUpper(Eigen::MatrixXd a) {
  for (int j = 1; j < a.cols(); ++j) {
    for (int i = 0; i < j; ++i)
      a(i, j) = std::numeric_limits<double>::quiet_NaN();
  }
  return a;
}

std::vector<CholeskyKernel> Kernels() {
  std::vector<CholeskyKernel> k = {CholeskyKernel::kPortable};
  if (CpuHasAvx2Fma()) k.push_back(CholeskyKernel::kAvx2Fma);
  return k;
}

const char* Name(CholeskyKernel k) {
  return k == CholeskyKernel::kAvx2Fma ? "avx2+fma" : "portable";
}

// 1 and 7: a single partial block; 9k + 1 (a block of 9-column cameras
// plus one): 64 (one full block), 127, 199 (partial blocks, tiles, tasks);
// 500: several tasks per step for both threads.
const int kSizes[] = {1, 7, 10, 64, 127, 199, 500};

TEST(DenseCholesky, SolveEqualsEigensLlt) {
  if (!CpuHasAvx2Fma()) {
    std::cout << "no AVX2+FMA on this CPU: the portable kernel only\n";
  }
  ThreadPool pool(2);
  for (const CholeskyKernel kernel : Kernels()) {
    for (const int n : kSizes) {
      const Eigen::MatrixXd a = RandomSpd(n, 7 + n);
      Eigen::VectorXd b = Eigen::VectorXd::LinSpaced(n, -1.0, 2.0);
      const Eigen::VectorXd expected = a.llt().solve(b);
      Eigen::MatrixXd l = WithNanUpper(a);
      DenseCholesky cholesky(n, kernel);
      ASSERT_TRUE(cholesky.Factor(l.data(), pool)) << Name(kernel) << " " << n;
      cholesky.Solve(l.data(), b.data());
      EXPECT_LE((b - expected).norm(), 1e-10 * expected.norm())
          << Name(kernel) << " n=" << n;
      // The factor itself, against Eigen's.
      const Eigen::MatrixXd eigen_l = a.llt().matrixL();
      const Eigen::MatrixXd ours = l.triangularView<Eigen::Lower>();
      EXPECT_LE((ours - eigen_l).norm(), 1e-12 * eigen_l.norm())
          << Name(kernel) << " n=" << n;
      EXPECT_TRUE(std::isnan(l(0, n - 1)) || n == 1)
          << "upper triangle written";
    }
  }
}

TEST(DenseCholesky, FactorIsBitIdenticalForOneAndTwoThreads) {
  ThreadPool one(1), two(2);
  for (const CholeskyKernel kernel : Kernels()) {
    for (const int n : kSizes) {
      const Eigen::MatrixXd a = RandomSpd(n, 11 + n);
      Eigen::MatrixXd l1 = a, l2 = a;
      DenseCholesky cholesky(n, kernel);
      ASSERT_TRUE(cholesky.Factor(l1.data(), one));
      ASSERT_TRUE(cholesky.Factor(l2.data(), two));
      EXPECT_EQ(std::memcmp(l1.data(), l2.data(), sizeof(double) * a.size()), 0)
          << Name(kernel) << " n=" << n;
    }
  }
}

TEST(DenseCholesky, RefusesAMatrixThatIsNotPositiveDefinite) {
  ThreadPool pool(2);
  for (const CholeskyKernel kernel : Kernels()) {
    for (const int n : {7, 199}) {
      // One negative eigenvalue (about v^T a v - 10 < 0).
      Eigen::MatrixXd a = RandomSpd(n, 3);
      const Eigen::VectorXd v = Eigen::VectorXd::Ones(n).normalized();
      a -= 10.0 * v * v.transpose();
      DenseCholesky cholesky(n, kernel);
      EXPECT_FALSE(cholesky.Factor(a.data(), pool)) << Name(kernel) << n;
    }
  }
}

}  // namespace
}  // namespace vantage::internal
