// A Reconstruction holds cameras, images and 3D points, and keeps every
// observation and its track element consistent with each other.
#pragma once

#include <map>
#include <optional>

#include "pipeline/model/types.h"

namespace vantage {

class Reconstruction {
 public:
  CameraId AddCamera(Camera camera);  // assigns camera_id if it is 0 or taken
  // The image's observations are kept as its 2D features, but any link to
  // a 3D point is cleared: links are made through AddTrackElement.
  ImageId AddImage(Image image);
  Point3DId AddPoint(Point3D point);  // track must be empty
  // A model read back exactly (a cluster's model from its job,
  // pipeline/stages/cluster_model_store.h): the point keeps its stored id,
  // which must exceed every id given so far; next_point_id() restores
  // where later ids start, so the copy grows exactly as the original.
  Point3DId AddPointWithId(Point3DId id, Point3D point);
  Point3DId next_point_id() const { return next_point_id_; }
  void set_next_point_id(Point3DId next);  // not below the current one
  // Appends a 2D feature observing `point_id` (kNoPoint3D: none) and its
  // track element.
  Point2DIdx AddObservation(ImageId image_id, const Eigen::Vector2d& xy,
                            Point3DId point_id);
  // Links the existing feature `idx` of an image to a point.
  void AddTrackElement(Point3DId point_id, ImageId image_id, Point2DIdx idx);
  // Unlinks one feature from its point; a point left with fewer than
  // `min_track` elements is deleted. Returns true if the point was deleted.
  bool DeleteTrackElement(ImageId image_id, Point2DIdx idx,
                          size_t min_track = 2);
  void DeletePoint(Point3DId point_id);  // and every link to it

  const std::map<CameraId, Camera>& cameras() const { return cameras_; }
  const std::map<ImageId, Image>& images() const { return images_; }
  const std::map<Point3DId, Point3D>& points() const { return points_; }
  std::map<CameraId, Camera>& mutable_cameras() { return cameras_; }
  std::map<ImageId, Image>& mutable_images() { return images_; }
  std::map<Point3DId, Point3D>& mutable_points() { return points_; }

  const Camera& camera(CameraId id) const { return cameras_.at(id); }
  const Image& image(ImageId id) const { return images_.at(id); }
  const Point3D& point(Point3DId id) const { return points_.at(id); }

  size_t NumObservations() const;  // features linked to a 3D point
  size_t NumRegisteredImages() const;

  // Pixel of a world point in an image; nullopt behind the camera.
  std::optional<Eigen::Vector2d> Project(const Image& image,
                                         const Eigen::Vector3d& xyz) const;
  // Reprojection residual of one observation (predicted minus measured);
  // nullopt if the feature has no 3D point or it is behind the camera.
  std::optional<Eigen::Vector2d> Residual(const Image& image,
                                          const Observation& obs) const;
  // Root mean square of the per-observation reprojection error, in pixels.
  double RmsReprojectionError() const;
  // COLMAP's "Mean reprojection error" (model_analyzer, the mapper's log):
  // each point's mean error over its track, then the mean over points.
  // Every point weighs the same whatever its track length, so two-view
  // points (which triangulation fits closely) count as much as long
  // tracks; the per-observation mean weighs each measurement the same.
  // Both are reported so that a comparison with COLMAP is like for like.
  double MeanPointReprojectionError() const;

 private:
  std::map<CameraId, Camera> cameras_;
  std::map<ImageId, Image> images_;
  std::map<Point3DId, Point3D> points_;
  Point3DId next_point_id_ = 1;  // ids are never reused after a deletion
};

}  // namespace vantage
