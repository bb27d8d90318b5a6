#include "pipeline/model/camera_model.h"

#include <cmath>

namespace vantage {

namespace {
const std::vector<CameraModelInfo>& ModelTable() {
  static const std::vector<CameraModelInfo> table = {
      {CameraModelId::kPinhole,
       "PINHOLE",
       4,
       "fx,fy,cx,cy",
       {0, 1},
       {2, 3},
       {}},
      {CameraModelId::kSimpleRadial,
       "SIMPLE_RADIAL",
       4,
       "f,cx,cy,k",
       {0},
       {1, 2},
       {3}},
      {CameraModelId::kRadial,
       "RADIAL",
       5,
       "f,cx,cy,k1,k2",
       {0},
       {1, 2},
       {3, 4}},
      {CameraModelId::kBal, "BAL", 3, "f,k1,k2", {0}, {}, {1, 2}},
  };
  return table;
}
}  // namespace

const CameraModelInfo& ModelInfo(CameraModelId id) {
  return ModelTable()[static_cast<int>(id)];
}

std::optional<CameraModelId> ModelFromName(const std::string& name) {
  for (const CameraModelInfo& info : ModelTable()) {
    if (name == info.name) return info.id;
  }
  return std::nullopt;
}

const std::vector<CameraModelId>& AllCameraModels() {
  static const std::vector<CameraModelId> all = {
      CameraModelId::kPinhole, CameraModelId::kSimpleRadial,
      CameraModelId::kRadial, CameraModelId::kBal};
  return all;
}

Eigen::Matrix3d CalibrationMatrix(CameraModelId id, const double* params) {
  const CameraModelInfo& info = ModelInfo(id);
  Eigen::Matrix3d K = Eigen::Matrix3d::Identity();
  K(0, 0) = params[info.focal_indices.front()];
  K(1, 1) = params[info.focal_indices.back()];
  K(0, 2) = params[info.principal_point_indices[0]];
  K(1, 2) = params[info.principal_point_indices[1]];
  return K;
}

double MeanFocalLength(CameraModelId id, const double* params) {
  const CameraModelInfo& info = ModelInfo(id);
  double sum = 0;
  for (int i : info.focal_indices) sum += params[i];
  return sum / info.focal_indices.size();
}

void SetFocalLength(CameraModelId id, double* params, double focal) {
  for (int i : ModelInfo(id).focal_indices) params[i] = focal;
}

Eigen::Vector2d PixelToNormalized(CameraModelId id, const double* params,
                                  const Eigen::Vector2d& pixel) {
  switch (id) {
    case CameraModelId::kPinhole:
      return {(pixel.x() - params[2]) / params[0],
              (pixel.y() - params[3]) / params[1]};
    case CameraModelId::kBal:
      // BAL: pixel = f d(r) (-x/z, -y/z); return (x/z, y/z) after undoing d.
    case CameraModelId::kSimpleRadial:
    case CameraModelId::kRadial: {
      const bool bal = id == CameraModelId::kBal;
      const double f = params[0];
      const double cx = bal ? 0 : params[1], cy = bal ? 0 : params[2];
      const double k1 = bal ? params[1] : params[3];
      const double k2 =
          bal ? params[2] : (id == CameraModelId::kRadial ? params[4] : 0.0);
      const Eigen::Vector2d distorted((pixel.x() - cx) / f,
                                      (pixel.y() - cy) / f);
      // Solve d(r) r = r_d for the undistorted radius r by Newton's method.
      const double rd = distorted.norm();
      double r = rd;
      for (int i = 0; i < 20 && rd > 0; ++i) {
        const double r2 = r * r;
        const double g = r * (1 + k1 * r2 + k2 * r2 * r2) - rd;
        const double dg = 1 + 3 * k1 * r2 + 5 * k2 * r2 * r2;
        if (dg <= 0) break;
        const double step = g / dg;
        r -= step;
        if (std::abs(step) < 1e-15 * (1 + r)) break;
      }
      Eigen::Vector2d uv = rd > 0 ? Eigen::Vector2d(distorted * (r / rd))
                                  : Eigen::Vector2d::Zero();
      return bal ? Eigen::Vector2d(-uv) : uv;
    }
  }
  return Eigen::Vector2d::Zero();
}

std::optional<int> ColmapModelId(CameraModelId id) {
  switch (id) {
    case CameraModelId::kPinhole:
      return 1;
    case CameraModelId::kSimpleRadial:
      return 2;
    case CameraModelId::kRadial:
      return 3;
    case CameraModelId::kBal:
      break;
  }
  return std::nullopt;
}

std::optional<CameraModelId> ModelFromColmapId(int id) {
  switch (id) {
    case 0:
    case 1:
      return CameraModelId::kPinhole;
    case 2:
      return CameraModelId::kSimpleRadial;
    case 3:
      return CameraModelId::kRadial;
    default:
      return std::nullopt;
  }
}

}  // namespace vantage
