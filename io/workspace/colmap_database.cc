// What COLMAP's database and ours share beyond the tables: the model ids
// and the homography's coordinates (the reader and the writer are
// colmap_database_reader.cc and colmap_database_writer.cc).
#include "io/workspace/colmap_database.h"

#include <Eigen/LU>

namespace vantage {
namespace {

// The pinhole part of a camera's intrinsics.
Eigen::Matrix3d CalibrationMatrix(const Camera& camera) {
  const CameraModelInfo& info = ModelInfo(camera.model);
  Eigen::Matrix3d K = Eigen::Matrix3d::Identity();
  K(0, 0) = camera.params[info.focal_indices.front()];
  K(1, 1) = camera.params[info.focal_indices.back()];
  K(0, 2) = camera.params[info.principal_point_indices[0]];
  K(1, 2) = camera.params[info.principal_point_indices[1]];
  return K;
}

}  // namespace

Eigen::Matrix3d HomographyToPixels(const Eigen::Matrix3d& normalized,
                                   const Camera& camera1,
                                   const Camera& camera2) {
  return CalibrationMatrix(camera2) * normalized *
         CalibrationMatrix(camera1).inverse();
}

Eigen::Matrix3d HomographyToNormalized(const Eigen::Matrix3d& pixels,
                                       const Camera& camera1,
                                       const Camera& camera2) {
  return CalibrationMatrix(camera2).inverse() * pixels *
         CalibrationMatrix(camera1);
}

}  // namespace vantage
