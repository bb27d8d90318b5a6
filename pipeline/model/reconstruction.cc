#include "pipeline/model/reconstruction.h"

#include <ceres/rotation.h>

#include <Eigen/Geometry>
#include <cmath>
#include <stdexcept>

namespace vantage {

Eigen::Matrix3d Pose::Rotation() const {
  Eigen::Matrix3d r;
  ceres::AngleAxisToRotationMatrix(angle_axis(),
                                   ceres::ColumnMajorAdapter3x3(r.data()));
  return r;
}

Eigen::Vector3d Pose::Translation() const {
  return Eigen::Vector3d(translation()[0], translation()[1], translation()[2]);
}

Eigen::Vector3d Pose::Center() const {
  return -Rotation().transpose() * Translation();
}

Eigen::Vector3d Pose::Apply(const Eigen::Vector3d& world) const {
  Eigen::Vector3d cam;
  ceres::AngleAxisRotatePoint(angle_axis(), world.data(), cam.data());
  return cam + Translation();
}

Pose Pose::FromRotationTranslation(const Eigen::Matrix3d& rotation,
                                   const Eigen::Vector3d& translation) {
  Pose pose;
  ceres::RotationMatrixToAngleAxis(
      ceres::ColumnMajorAdapter3x3(rotation.data()), pose.angle_axis());
  for (int i = 0; i < 3; ++i) pose.translation()[i] = translation[i];
  return pose;
}

CameraId Reconstruction::AddCamera(Camera camera) {
  if (camera.camera_id == 0 || cameras_.count(camera.camera_id)) {
    camera.camera_id = cameras_.empty() ? 1 : cameras_.rbegin()->first + 1;
  }
  const CameraId id = camera.camera_id;
  cameras_.emplace(id, std::move(camera));
  return id;
}

ImageId Reconstruction::AddImage(Image image) {
  if (!cameras_.count(image.camera_id)) {
    throw std::invalid_argument("AddImage: unknown camera id");
  }
  if (image.image_id == 0 || images_.count(image.image_id)) {
    image.image_id = images_.empty() ? 1 : images_.rbegin()->first + 1;
  }
  for (Observation& obs : image.observations) obs.point3d_id = kNoPoint3D;
  const ImageId id = image.image_id;
  images_.emplace(id, std::move(image));
  return id;
}

Point3DId Reconstruction::AddPoint(Point3D point) {
  const Point3DId id = next_point_id_++;
  point.track.clear();
  points_.emplace(id, std::move(point));
  return id;
}

Point3DId Reconstruction::AddPointWithId(Point3DId id, Point3D point) {
  if (id < next_point_id_) {
    throw std::invalid_argument("AddPointWithId: id already given");
  }
  next_point_id_ = id;
  return AddPoint(std::move(point));
}

void Reconstruction::set_next_point_id(Point3DId next) {
  if (next < next_point_id_) {
    throw std::invalid_argument("set_next_point_id: below an id given");
  }
  next_point_id_ = next;
}

Point2DIdx Reconstruction::AddObservation(ImageId image_id,
                                          const Eigen::Vector2d& xy,
                                          Point3DId point_id) {
  Image& image = images_.at(image_id);
  const Point2DIdx idx = static_cast<Point2DIdx>(image.observations.size());
  if (point_id == kNoPoint3D) {
    image.observations.push_back({xy, kNoPoint3D});
    return idx;
  }
  Point3D& point = points_.at(point_id);
  image.observations.push_back({xy, point_id});
  point.track.push_back({image_id, idx});
  return idx;
}

void Reconstruction::AddTrackElement(Point3DId point_id, ImageId image_id,
                                     Point2DIdx idx) {
  Observation& obs = images_.at(image_id).observations.at(idx);
  if (obs.HasPoint3D()) {
    throw std::invalid_argument("AddTrackElement: feature already linked");
  }
  obs.point3d_id = point_id;
  points_.at(point_id).track.push_back({image_id, idx});
}

bool Reconstruction::DeleteTrackElement(ImageId image_id, Point2DIdx idx,
                                        size_t min_track) {
  Observation& obs = images_.at(image_id).observations.at(idx);
  if (!obs.HasPoint3D()) return false;
  const Point3DId point_id = obs.point3d_id;
  obs.point3d_id = kNoPoint3D;
  auto& track = points_.at(point_id).track;
  for (size_t i = 0; i < track.size(); ++i) {
    if (track[i].image_id == image_id && track[i].point2d_idx == idx) {
      track.erase(track.begin() + i);
      break;
    }
  }
  if (track.size() < min_track) {
    DeletePoint(point_id);
    return true;
  }
  return false;
}

void Reconstruction::DeletePoint(Point3DId point_id) {
  auto it = points_.find(point_id);
  if (it == points_.end()) return;
  for (const TrackElement& el : it->second.track) {
    images_.at(el.image_id).observations.at(el.point2d_idx).point3d_id =
        kNoPoint3D;
  }
  points_.erase(it);
}

size_t Reconstruction::NumObservations() const {
  size_t n = 0;
  for (const auto& [id, point] : points_) n += point.track.size();
  return n;
}

size_t Reconstruction::NumRegisteredImages() const {
  size_t n = 0;
  for (const auto& [id, image] : images_) n += image.registered;
  return n;
}

std::optional<Eigen::Vector2d> Reconstruction::Project(
    const Image& image, const Eigen::Vector3d& xyz) const {
  const Camera& cam = cameras_.at(image.camera_id);
  return ProjectInFront(cam.model, cam.params.data(), image.pose.Apply(xyz));
}

std::optional<Eigen::Vector2d> Reconstruction::Residual(
    const Image& image, const Observation& obs) const {
  if (!obs.HasPoint3D()) return std::nullopt;
  auto pixel = Project(image, points_.at(obs.point3d_id).xyz);
  if (!pixel) return std::nullopt;
  return *pixel - obs.xy;
}

double Reconstruction::RmsReprojectionError() const {
  double sum = 0;
  size_t n = 0;
  for (const auto& [id, image] : images_) {
    if (!image.registered) continue;
    for (const Observation& obs : image.observations) {
      if (!obs.HasPoint3D()) continue;
      if (auto r = Residual(image, obs)) {
        sum += r->squaredNorm();
        ++n;
      }
    }
  }
  return n ? std::sqrt(sum / n) : 0.0;
}

double Reconstruction::MeanPointReprojectionError() const {
  double sum_of_point_means = 0;
  size_t points_with_error = 0;
  for (const auto& [id, point] : points_) {
    double sum = 0;
    size_t n = 0;
    for (const TrackElement& element : point.track) {
      const Image& image = images_.at(element.image_id);
      if (!image.registered) continue;
      if (auto r = Residual(image, image.observations[element.point2d_idx])) {
        sum += r->norm();
        ++n;
      }
    }
    if (n == 0) continue;
    sum_of_point_means += sum / n;
    ++points_with_error;
  }
  return points_with_error ? sum_of_point_means / points_with_error : 0.0;
}

}  // namespace vantage
