// The analytic Jacobians of every camera model against Ceres' autodiff of
// the same projection formula, at random poses, points and intrinsics.
#include <ceres/autodiff_cost_function.h>
#include <ceres/rotation.h>
#include <gtest/gtest.h>

#include <random>

#include "ba/problem/reprojection_cost.h"

namespace vantage {
namespace {

// R(w) X = X + s w x X + c w x (w x X), with s = sin t / t and
// c = (1 - cos t) / t^2 by Taylor series near zero. Unlike Ceres'
// AngleAxisRotatePoint, whose small-angle branch is only first order, its
// derivative is exact there too, so it can check the analytic Jacobian.
template <typename T>
void RotatePoint(const T* w, const T* x, T* out) {
  const T t2 = w[0] * w[0] + w[1] * w[1] + w[2] * w[2];
  T s, c;
  if (t2 > T(1e-8)) {
    const T t = ceres::sqrt(t2);
    s = ceres::sin(t) / t;
    c = (T(1) - ceres::cos(t)) / t2;
  } else {
    s = T(1) - t2 / T(6) + t2 * t2 / T(120);
    c = T(0.5) - t2 / T(24) + t2 * t2 / T(720);
  }
  T wx[3], wwx[3];
  ceres::CrossProduct(w, x, wx);
  ceres::CrossProduct(w, wx, wwx);
  for (int i = 0; i < 3; ++i) out[i] = x[i] + s * wx[i] + c * wwx[i];
}

struct AutodiffReprojection {
  CameraModelId model;
  Eigen::Vector2d observed;
  template <typename T>
  bool operator()(const T* pose, const T* intrinsics, const T* point,
                  T* residual) const {
    T p[3];
    RotatePoint(pose, point, p);
    for (int i = 0; i < 3; ++i) p[i] += pose[3 + i];
    T pixel[2];
    ProjectWithModel(model, intrinsics, p, pixel);
    residual[0] = pixel[0] - T(observed[0]);
    residual[1] = pixel[1] - T(observed[1]);
    return true;
  }
};

template <int N>
ceres::CostFunction* MakeAutodiff(CameraModelId model,
                                  const Eigen::Vector2d& obs) {
  return new ceres::AutoDiffCostFunction<AutodiffReprojection, 2, 6, N, 3>(
      new AutodiffReprojection{model, obs});
}

ceres::CostFunction* AutodiffFor(CameraModelId model,
                                 const Eigen::Vector2d& obs) {
  switch (ModelInfo(model).num_params) {
    case 3:
      return MakeAutodiff<3>(model, obs);
    case 4:
      return MakeAutodiff<4>(model, obs);
    case 5:
      return MakeAutodiff<5>(model, obs);
  }
  return nullptr;
}

std::vector<double> RandomIntrinsics(CameraModelId model, std::mt19937& rng) {
  std::uniform_real_distribution<double> f(500, 1500), c(300, 700),
      k(-0.2, 0.2);
  switch (model) {
    case CameraModelId::kPinhole:
      return {f(rng), f(rng), c(rng), c(rng)};
    case CameraModelId::kSimpleRadial:
      return {f(rng), c(rng), c(rng), k(rng)};
    case CameraModelId::kRadial:
      return {f(rng), c(rng), c(rng), k(rng), k(rng)};
    case CameraModelId::kBal:
      return {f(rng), k(rng), k(rng)};
  }
  return {};
}

double RelativeDifference(double a, double b) {
  return std::abs(a - b) / std::max(1.0, std::max(std::abs(a), std::abs(b)));
}

class ReprojectionJacobianTest
    : public ::testing::TestWithParam<CameraModelId> {};

TEST_P(ReprojectionJacobianTest, AnalyticMatchesAutodiff) {
  const CameraModelId model = GetParam();
  const int n = ModelInfo(model).num_params;
  std::mt19937 rng(7);
  std::uniform_real_distribution<double> angle(-1.5, 1.5), unit(-1, 1);
  for (int trial = 0; trial < 200; ++trial) {
    double pose[6];
    // Include rotations near zero, where the Taylor branch is taken.
    const double scale = trial % 10 == 0 ? 1e-6 : 1.0;
    for (int i = 0; i < 3; ++i) pose[i] = scale * angle(rng);
    for (int i = 3; i < 6; ++i) pose[i] = unit(rng);
    std::vector<double> k = RandomIntrinsics(model, rng);
    // A point in front of the camera: z > 0 (COLMAP) or z < 0 (BAL).
    const double depth = LooksDownPositiveZ(model) ? 4.0 : -4.0;
    double cam[3] = {0.5 * unit(rng), 0.5 * unit(rng), depth + unit(rng)};
    double point[3];
    double back[3] = {cam[0] - pose[3], cam[1] - pose[4], cam[2] - pose[5]};
    double inverse[3] = {-pose[0], -pose[1], -pose[2]};
    ceres::AngleAxisRotatePoint(inverse, back, point);
    const Eigen::Vector2d observed(unit(rng) * 100, unit(rng) * 100);

    std::unique_ptr<ceres::CostFunction> reference(
        AutodiffFor(model, observed));
    double r_ref[2], j_ref_pose[12], j_ref_k[10], j_ref_point[6];
    const double* params[] = {pose, k.data(), point};
    double* j_ref[] = {j_ref_pose, j_ref_k, j_ref_point};
    ASSERT_TRUE(reference->Evaluate(params, r_ref, j_ref));

    // Split layout.
    std::unique_ptr<ceres::CostFunction> split(
        CreateReprojectionCost(model, CostLayout::kSplit, observed));
    double r[2], j_pose[12], j_k[10], j_point[6];
    double* j_split[] = {j_pose, j_k, j_point};
    ASSERT_TRUE(split->Evaluate(params, r, j_split));
    for (int i = 0; i < 2; ++i) EXPECT_NEAR(r[i], r_ref[i], 1e-9);
    for (int i = 0; i < 12; ++i) {
      EXPECT_LT(RelativeDifference(j_pose[i], j_ref_pose[i]), 1e-9)
          << "trial " << trial << " entry " << i;
    }
    for (int i = 0; i < 2 * n; ++i) {
      EXPECT_LT(RelativeDifference(j_k[i], j_ref_k[i]), 1e-9) << i;
    }
    for (int i = 0; i < 6; ++i) {
      EXPECT_LT(RelativeDifference(j_point[i], j_ref_point[i]), 1e-9) << i;
    }

    // Merged layout: the camera block is [pose | intrinsics].
    std::vector<double> camera(pose, pose + 6);
    camera.insert(camera.end(), k.begin(), k.end());
    std::unique_ptr<ceres::CostFunction> merged(
        CreateReprojectionCost(model, CostLayout::kMerged, observed));
    std::vector<double> j_camera(2 * (6 + n));
    double* j_merged[] = {j_camera.data(), j_point};
    const double* merged_params[] = {camera.data(), point};
    ASSERT_TRUE(merged->Evaluate(merged_params, r, j_merged));
    for (int row = 0; row < 2; ++row) {
      for (int c = 0; c < 6; ++c) {
        EXPECT_LT(RelativeDifference(j_camera[row * (6 + n) + c],
                                     j_ref_pose[row * 6 + c]),
                  1e-9);
      }
      for (int c = 0; c < n; ++c) {
        EXPECT_LT(RelativeDifference(j_camera[row * (6 + n) + 6 + c],
                                     j_ref_k[row * n + c]),
                  1e-9);
      }
    }
  }
}

INSTANTIATE_TEST_SUITE_P(
    AllModels, ReprojectionJacobianTest, ::testing::ValuesIn(AllCameraModels()),
    [](const ::testing::TestParamInfo<CameraModelId>& info) {
      std::string name = ModelInfo(info.param).name;
      name.erase(std::remove(name.begin(), name.end(), '_'), name.end());
      return name;
    });

}  // namespace
}  // namespace vantage
