#include "pipeline/undistort/undistort_model.h"

namespace vantage {
namespace {

// Mean residual of the point over its track in registered images; -1 when
// none can be measured.
double PointError(const Reconstruction& model, const Point3D& point) {
  double sum = 0;
  size_t n = 0;
  for (const TrackElement& el : point.track) {
    const Image& image = model.image(el.image_id);
    if (!image.registered) continue;
    const auto r = model.Residual(image, image.observations[el.point2d_idx]);
    if (!r) continue;
    sum += r->norm();
    ++n;
  }
  return n > 0 ? sum / static_cast<double>(n) : -1.0;
}

}  // namespace

Reconstruction UndistortModel(const Reconstruction& model,
                              const std::map<CameraId, Camera>& pinholes) {
  Reconstruction out = model;
  for (auto& [id, camera] : out.mutable_cameras()) camera = pinholes.at(id);
  for (auto& [id, image] : out.mutable_images()) {
    const Camera& before = model.camera(image.camera_id);
    const double* k = pinholes.at(image.camera_id).params.data();
    for (Observation& obs : image.observations) {
      const Eigen::Vector2d uv =
          PixelToNormalized(before.model, before.params.data(), obs.xy);
      obs.xy = {k[0] * uv.x() + k[2], k[1] * uv.y() + k[3]};
    }
  }
  for (auto& [id, point] : out.mutable_points()) {
    point.error = PointError(out, point);
  }
  return out;
}

}  // namespace vantage
