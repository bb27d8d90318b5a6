// Camera models with COLMAP's names and parameter orders, plus the BAL
// (Snavely) model. Each model maps a point in the camera frame to pixels.
#pragma once

#include <Eigen/Core>
#include <optional>
#include <string>
#include <vector>

namespace vantage {

enum class CameraModelId {
  kPinhole,       // fx fy cx cy
  kSimpleRadial,  // f cx cy k
  kRadial,        // f cx cy k1 k2
  kBal,           // f k1 k2; camera looks down -z, origin at the centre, y up
};

// What is known about a model without touching its parameters.
struct CameraModelInfo {
  CameraModelId id;
  const char* name;  // COLMAP's name ("PINHOLE", ...) or "BAL"
  int num_params;
  const char* param_names;  // comma separated, in storage order
  std::vector<int> focal_indices;
  std::vector<int> principal_point_indices;
  std::vector<int> distortion_indices;
};

const CameraModelInfo& ModelInfo(CameraModelId id);
std::optional<CameraModelId> ModelFromName(const std::string& name);
const std::vector<CameraModelId>& AllCameraModels();

// COLMAP's numeric model ids (colmap/base/camera_models.h), as its binary
// models and database.db store them: PINHOLE 1, SIMPLE_RADIAL 2, RADIAL 3;
// nullopt for BAL, which COLMAP lacks.
std::optional<int> ColmapModelId(CameraModelId id);
// The model a COLMAP id is read as: SIMPLE_PINHOLE (0: f cx cy) as
// PINHOLE with fx = fy (the reader expands its parameters); nullopt for
// COLMAP's models Vantage lacks (OPENCV, fisheye, ...).
std::optional<CameraModelId> ModelFromColmapId(int id);

// Projection of a camera-frame point to pixels. Templated so that the
// autodiff reference in tests and the analytic Jacobians share one formula.
template <typename T>
bool ProjectWithModel(CameraModelId id, const T* params, const T* point_cam,
                      T* pixel) {
  switch (id) {
    case CameraModelId::kPinhole: {
      const T u = point_cam[0] / point_cam[2];
      const T v = point_cam[1] / point_cam[2];
      pixel[0] = params[0] * u + params[2];
      pixel[1] = params[1] * v + params[3];
      return true;
    }
    case CameraModelId::kSimpleRadial: {
      const T u = point_cam[0] / point_cam[2];
      const T v = point_cam[1] / point_cam[2];
      const T d = T(1) + params[3] * (u * u + v * v);
      pixel[0] = params[0] * d * u + params[1];
      pixel[1] = params[0] * d * v + params[2];
      return true;
    }
    case CameraModelId::kRadial: {
      const T u = point_cam[0] / point_cam[2];
      const T v = point_cam[1] / point_cam[2];
      const T r2 = u * u + v * v;
      const T d = T(1) + r2 * (params[3] + params[4] * r2);
      pixel[0] = params[0] * d * u + params[1];
      pixel[1] = params[0] * d * v + params[2];
      return true;
    }
    case CameraModelId::kBal: {
      const T u = -point_cam[0] / point_cam[2];
      const T v = -point_cam[1] / point_cam[2];
      const T r2 = u * u + v * v;
      const T d = T(1) + r2 * (params[1] + params[2] * r2);
      pixel[0] = params[0] * d * u;
      pixel[1] = params[0] * d * v;
      return true;
    }
  }
  return false;
}

// Inverse of the projection for the COLMAP models: the normalised image
// point (u, v) with z = 1 whose projection is `pixel`, undistorting by
// Newton iterations where the model has radial terms.
Eigen::Vector2d PixelToNormalized(CameraModelId id, const double* params,
                                  const Eigen::Vector2d& pixel);

// The mean of the model's focal lengths (fx, fy for PINHOLE), in pixels:
// the scale that turns a pixel threshold into normalised units.
double MeanFocalLength(CameraModelId id, const double* params);
// The pinhole part of the intrinsics, K = [fx 0 cx; 0 fy cy; 0 0 1] (fx = fy
// for the models with one focal length); distortion is not in it.
Eigen::Matrix3d CalibrationMatrix(CameraModelId id, const double* params);
// Sets every focal parameter of the model (fx and fy for PINHOLE) to `focal`.
void SetFocalLength(CameraModelId id, double* params, double focal);

// True when the model's camera looks down +z (all COLMAP models); BAL
// cameras look down -z, so "in front" means z < 0 there.
inline bool LooksDownPositiveZ(CameraModelId id) {
  return id != CameraModelId::kBal;
}

// The pixel of a camera-frame point, or nullopt when it is not in front of
// the camera.
inline std::optional<Eigen::Vector2d> ProjectInFront(
    CameraModelId id, const double* params, const Eigen::Vector3d& point_cam) {
  const bool in_front =
      LooksDownPositiveZ(id) ? point_cam.z() > 0 : point_cam.z() < 0;
  if (!in_front) return std::nullopt;
  Eigen::Vector2d pixel;
  ProjectWithModel(id, params, point_cam.data(), pixel.data());
  return pixel;
}

}  // namespace vantage
