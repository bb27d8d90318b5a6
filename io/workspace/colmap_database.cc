// What COLMAP's database and ours share beyond the tables: the model ids
// and the homography's coordinates (the reader and the writer are
// colmap_database_reader.cc and colmap_database_writer.cc).
#include "io/workspace/colmap_database.h"

#include <Eigen/LU>

namespace vantage {
namespace {

Eigen::Matrix3d CalibrationMatrix(const Camera& camera) {
  return vantage::CalibrationMatrix(camera.model, camera.params.data());
}

}  // namespace

Eigen::Matrix3d HomographyToPixels(const Eigen::Matrix3d& normalized,
                                   const Camera& camera1,
                                   const Camera& camera2) {
  return CalibrationMatrix(camera2) * normalized *
         CalibrationMatrix(camera1).inverse();
}

ColmapDbTwoViewGeometry ColmapTwoViewGeometryOf(
    ImageId image_id1, ImageId image_id2, const TwoViewGeometry& geometry) {
  ColmapDbTwoViewGeometry g;
  g.image_id1 = image_id1;
  g.image_id2 = image_id2;
  // Our types are numbered as COLMAP's configurations 0..5.
  g.config = static_cast<int>(geometry.type);
  g.inlier_matches = geometry.inlier_matches;
  g.F = geometry.F;
  g.E = geometry.E;
  g.H = geometry.H;
  g.has_relative_pose = geometry.has_relative_pose;
  g.R = geometry.R;
  g.t = geometry.t;
  return g;
}

Eigen::Matrix3d HomographyToNormalized(const Eigen::Matrix3d& pixels,
                                       const Camera& camera1,
                                       const Camera& camera2) {
  return CalibrationMatrix(camera2).inverse() * pixels *
         CalibrationMatrix(camera1);
}

}  // namespace vantage
