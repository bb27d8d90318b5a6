// The block updates S_jk += J_a^T N J_b of the Schur complement's kernels
// (AVX2 + FMA where the CPU has them) against Eigen's product, on a block
// inside a wider strip (the stride) that already holds values.
#include "ba/native/schur_kernels.h"

#include <gtest/gtest.h>

#include <Eigen/Core>
#include <functional>
#include <random>

namespace vantage::internal {
namespace {

using RowMajor =
    Eigen::Matrix<double, Eigen::Dynamic, Eigen::Dynamic, Eigen::RowMajor>;

void ExpectKernelEqualsProduct(
    int size, const std::function<void(double*, int64_t, const double*,
                                       const double*, const double*)>& kernel) {
  std::mt19937 rng(7);
  std::uniform_real_distribution<double> u(-1.0, 1.0);
  auto random = [&](int rows, int cols) {
    RowMajor m(rows, cols);
    for (int i = 0; i < m.size(); ++i) m.data()[i] = u(rng);
    return m;
  };
  const RowMajor ja = random(2, size), jb = random(2, size), n = random(2, 2);
  const int stride = size + 5;  // the block sits in a wider strip
  RowMajor strip = random(size, stride);
  RowMajor expected = strip;
  expected.leftCols(size) += ja.transpose() * n * jb;
  kernel(strip.data(), stride, ja.data(), n.data(), jb.data());
  EXPECT_LT((strip - expected).cwiseAbs().maxCoeff(), 1e-14) << size;
  // Outside the block nothing is touched.
  EXPECT_EQ(strip.rightCols(5), expected.rightCols(5)) << size;
}

TEST(SchurKernels, PoseBlockUpdateEqualsTheProduct) {
  ExpectKernelEqualsProduct(6, AddJtNJ6);
}

TEST(SchurKernels, BalCameraBlockUpdateEqualsTheProduct) {
  ExpectKernelEqualsProduct(9, AddJtNJ9);
}

}  // namespace
}  // namespace vantage::internal
