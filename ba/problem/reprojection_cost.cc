#include "ba/problem/reprojection_cost.h"

#include <ceres/sized_cost_function.h>

#include <Eigen/Core>
#include <cstring>
#include <type_traits>

#include "ba/problem/rotation_jacobian.h"

namespace vantage {

namespace {

template <CameraModelId M>
struct Traits;
template <>
struct Traits<CameraModelId::kPinhole> {
  static constexpr int kNumParams = 4;
};
template <>
struct Traits<CameraModelId::kSimpleRadial> {
  static constexpr int kNumParams = 4;
};
template <>
struct Traits<CameraModelId::kRadial> {
  static constexpr int kNumParams = 5;
};
template <>
struct Traits<CameraModelId::kBal> {
  static constexpr int kNumParams = 3;
};

using RowMajor2x3 = Eigen::Matrix<double, 2, 3, Eigen::RowMajor>;

// The chain is pixel <- distorted (u, v) <- normalised (u, v) <- P <- pose,
// point; each factor is a small fixed-size matrix.
template <CameraModelId M>
bool EvaluateModel(const RotationWithJacobian& rot, const double* pose,
                   const double* k, const double* point, const double* observed,
                   double* residual, double* j_pose, double* j_intr,
                   double* j_point) {
  constexpr int kN = Traits<M>::kNumParams;
  const Eigen::Vector3d x(point[0], point[1], point[2]);
  const Eigen::Vector3d rx = rot.rotation * x;
  const Eigen::Vector3d p = rx + Eigen::Vector3d(pose[3], pose[4], pose[5]);
  if (p.z() == 0.0) return false;

  // BAL cameras look down -z: u = -x/z.
  constexpr double sign = M == CameraModelId::kBal ? -1.0 : 1.0;
  const double iz = 1.0 / p.z();
  const double u = sign * p.x() * iz;
  const double v = sign * p.y() * iz;

  double fx, fy, cx = 0, cy = 0, k1 = 0, k2 = 0;
  if constexpr (M == CameraModelId::kPinhole) {
    fx = k[0], fy = k[1], cx = k[2], cy = k[3];
  } else if constexpr (M == CameraModelId::kSimpleRadial) {
    fx = fy = k[0], cx = k[1], cy = k[2], k1 = k[3];
  } else if constexpr (M == CameraModelId::kRadial) {
    fx = fy = k[0], cx = k[1], cy = k[2], k1 = k[3], k2 = k[4];
  } else {
    fx = fy = k[0], k1 = k[1], k2 = k[2];
  }
  const double r2 = u * u + v * v;
  const double d = 1.0 + r2 * (k1 + k2 * r2);
  const double pd_x = d * u, pd_y = d * v;
  residual[0] = fx * pd_x + cx - observed[0];
  residual[1] = fy * pd_y + cy - observed[1];

  if (j_intr) {
    Eigen::Map<Eigen::Matrix<double, 2, kN, Eigen::RowMajor>> j(j_intr);
    if constexpr (M == CameraModelId::kPinhole) {
      j << u, 0, 1, 0, 0, v, 0, 1;
    } else if constexpr (M == CameraModelId::kSimpleRadial) {
      j << pd_x, 1, 0, fx * r2 * u, pd_y, 0, 1, fx * r2 * v;
    } else if constexpr (M == CameraModelId::kRadial) {
      const double r4 = r2 * r2;
      j << pd_x, 1, 0, fx * r2 * u, fx * r4 * u, pd_y, 0, 1, fx * r2 * v,
          fx * r4 * v;
    } else {
      const double r4 = r2 * r2;
      j << pd_x, fx * r2 * u, fx * r4 * u, pd_y, fx * r2 * v, fx * r4 * v;
    }
  }
  if (!j_pose && !j_point) return true;

  // d(pixel)/d(u, v): diag(f) (d I + 2 d'(r2) [u v]^T [u v]).
  const double dd = 2.0 * (k1 + 2.0 * k2 * r2);
  Eigen::Matrix2d j_uv;
  j_uv << fx * (d + dd * u * u), fx * dd * u * v, fy * dd * u * v,
      fy * (d + dd * v * v);
  // d(u, v)/dP.
  RowMajor2x3 j_proj;
  j_proj << sign * iz, 0, -u * iz, 0, sign * iz, -v * iz;
  const RowMajor2x3 j_p = j_uv * j_proj;  // d(pixel)/dP

  if (j_point) {
    Eigen::Map<RowMajor2x3> j(j_point);
    j = j_p * rot.rotation;
  }
  if (j_pose) {
    Eigen::Map<Eigen::Matrix<double, 2, 6, Eigen::RowMajor>> j(j_pose);
    j.leftCols<3>() = -j_p * Skew(rx) * rot.left_jacobian;
    j.rightCols<3>() = j_p;
  }
  return true;
}

// One observation in a cost function's block layout (see the header).
template <CameraModelId M>
bool EvaluateBlocks(const RotationWithJacobian& rot, CostLayout layout,
                    double const* const* blocks, const double* observed,
                    double* residual, double** jacobians) {
  constexpr int kN = Traits<M>::kNumParams;
  if (layout == CostLayout::kSplit) {
    return EvaluateModel<M>(rot, blocks[0], blocks[1], blocks[2], observed,
                            residual, jacobians ? jacobians[0] : nullptr,
                            jacobians ? jacobians[1] : nullptr,
                            jacobians ? jacobians[2] : nullptr);
  }
  double* j_camera = jacobians ? jacobians[0] : nullptr;
  double* j_point = jacobians ? jacobians[1] : nullptr;
  if (!j_camera) {
    return EvaluateModel<M>(rot, blocks[0], blocks[0] + 6, blocks[1], observed,
                            residual, nullptr, nullptr, j_point);
  }
  double j_pose[12], j_intr[2 * kN];
  if (!EvaluateModel<M>(rot, blocks[0], blocks[0] + 6, blocks[1], observed,
                        residual, j_pose, j_intr, j_point)) {
    return false;
  }
  // Interleave into the row-major 2 x (6 + N) camera block.
  for (int r = 0; r < 2; ++r) {
    std::memcpy(j_camera + r * (6 + kN), j_pose + r * 6, 6 * sizeof(double));
    std::memcpy(j_camera + r * (6 + kN) + 6, j_intr + r * kN,
                kN * sizeof(double));
  }
  return true;
}

template <CameraModelId M>
class SplitCost
    : public ceres::SizedCostFunction<2, 6, Traits<M>::kNumParams, 3> {
 public:
  explicit SplitCost(const Eigen::Vector2d& observed) : observed_(observed) {}
  bool Evaluate(double const* const* params, double* residuals,
                double** jacobians) const override {
    return EvaluateBlocks<M>(AngleAxisRotation(params[0]), CostLayout::kSplit,
                             params, observed_.data(), residuals, jacobians);
  }

 private:
  const Eigen::Vector2d observed_;
};

template <CameraModelId M>
class MergedCost
    : public ceres::SizedCostFunction<2, 6 + Traits<M>::kNumParams, 3> {
 public:
  explicit MergedCost(const Eigen::Vector2d& observed) : observed_(observed) {}
  bool Evaluate(double const* const* params, double* residuals,
                double** jacobians) const override {
    return EvaluateBlocks<M>(AngleAxisRotation(params[0]), CostLayout::kMerged,
                             params, observed_.data(), residuals, jacobians);
  }

 private:
  const Eigen::Vector2d observed_;
};

// Calls f(std::integral_constant<CameraModelId, M>) for the model M that
// `model` names: the one place that turns the run-time model into the
// compile-time one; `fallback` for a value outside the enum.
template <typename R, typename F>
R WithModel(CameraModelId model, R fallback, F&& f) {
  switch (model) {
    case CameraModelId::kPinhole:
      return f(
          std::integral_constant<CameraModelId, CameraModelId::kPinhole>());
    case CameraModelId::kSimpleRadial:
      return f(std::integral_constant<CameraModelId,
                                      CameraModelId::kSimpleRadial>());
    case CameraModelId::kRadial:
      return f(std::integral_constant<CameraModelId, CameraModelId::kRadial>());
    case CameraModelId::kBal:
      return f(std::integral_constant<CameraModelId, CameraModelId::kBal>());
  }
  return fallback;
}

}  // namespace

bool EvaluateReprojectionBlocks(CameraModelId model, CostLayout layout,
                                double const* const* blocks,
                                const double* observed, double* residual,
                                double** jacobians) {
  return EvaluateReprojectionBlocks(model, layout, AngleAxisRotation(blocks[0]),
                                    blocks, observed, residual, jacobians);
}

bool EvaluateReprojectionBlocks(CameraModelId model, CostLayout layout,
                                const RotationWithJacobian& rotation,
                                double const* const* blocks,
                                const double* observed, double* residual,
                                double** jacobians) {
  return WithModel(model, false, [&](auto m) {
    return EvaluateBlocks<decltype(m)::value>(rotation, layout, blocks,
                                              observed, residual, jacobians);
  });
}

ceres::CostFunction* CreateReprojectionCost(CameraModelId model,
                                            CostLayout layout,
                                            const Eigen::Vector2d& observed) {
  return WithModel(model, static_cast<ceres::CostFunction*>(nullptr),
                   [&](auto m) -> ceres::CostFunction* {
                     constexpr CameraModelId M = decltype(m)::value;
                     if (layout == CostLayout::kMerged)
                       return new MergedCost<M>(observed);
                     return new SplitCost<M>(observed);
                   });
}

}  // namespace vantage
