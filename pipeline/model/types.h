// The plain data every stage shares: cameras (intrinsics), images (poses),
// 3D points with colour and track. Ids are typedefs, as in COLMAP.
#pragma once

#include <Eigen/Core>
#include <array>
#include <cstdint>
#include <string>
#include <vector>

#include "pipeline/model/camera_model.h"

namespace vantage {

using CameraId = uint32_t;
using ImageId = uint32_t;
using Point3DId = uint64_t;
using Point2DIdx = uint32_t;

// Intrinsics shared by every image taken with this camera.
struct Camera {
  CameraId camera_id = 0;
  CameraModelId model = CameraModelId::kPinhole;
  int width = 0;
  int height = 0;
  std::vector<double> params;  // in the model's storage order
};

// World-to-camera rigid motion x_cam = R(angle_axis) * x_world + t, stored
// as six contiguous doubles so that Ceres can optimise it in place.
struct Pose {
  std::array<double, 6> params{};  // angle-axis (3), then translation (3)

  double* angle_axis() { return params.data(); }
  const double* angle_axis() const { return params.data(); }
  double* translation() { return params.data() + 3; }
  const double* translation() const { return params.data() + 3; }

  Eigen::Matrix3d Rotation() const;
  Eigen::Vector3d Translation() const;
  Eigen::Vector3d Center() const;  // camera centre in world coordinates
  Eigen::Vector3d Apply(const Eigen::Vector3d& world) const;
  static Pose FromRotationTranslation(const Eigen::Matrix3d& rotation,
                                      const Eigen::Vector3d& translation);
};

// Point ids start at 1; 0 marks a 2D feature with no 3D point.
constexpr Point3DId kNoPoint3D = 0;

// A 2D feature of an image and the 3D point it observes, if any.
struct Observation {
  Eigen::Vector2d xy = Eigen::Vector2d::Zero();  // pixel coordinates
  Point3DId point3d_id = kNoPoint3D;
  bool HasPoint3D() const { return point3d_id != kNoPoint3D; }
};

struct Image {
  ImageId image_id = 0;
  std::string name;
  CameraId camera_id = 0;
  Pose pose;
  bool registered = true;
  // Every 2D feature of the image (the keypoints, for images from photos),
  // each linked to the 3D point it observes or to none.
  std::vector<Observation> observations;
};

// How many of the image's features observe a 3D point: the points its
// pose rests on.
inline int NumPointsSeen(const Image& image) {
  int seen = 0;
  for (const Observation& obs : image.observations) seen += obs.HasPoint3D();
  return seen;
}

struct TrackElement {
  ImageId image_id = 0;
  Point2DIdx point2d_idx = 0;  // index into Image::observations
};

struct Point3D {
  Eigen::Vector3d xyz = Eigen::Vector3d::Zero();
  std::array<uint8_t, 3> color{{128, 128, 128}};
  double error = -1;  // mean reprojection error in px, -1 if unknown
  std::vector<TrackElement> track;
};

}  // namespace vantage
