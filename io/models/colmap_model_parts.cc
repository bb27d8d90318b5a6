#include "io/models/colmap_model_parts.h"

#include <ceres/rotation.h>

#include <cmath>
#include <filesystem>
#include <system_error>

#include "pipeline/base/error.h"

namespace vantage::io_internal {

void PrepareColmapFolder(const Reconstruction& reconstruction,
                         const std::string& dir) {
  for (const auto& [camera_id, camera] : reconstruction.cameras()) {
    if (camera.model == CameraModelId::kBal) {
      throw InputError(dir + ": camera " + std::to_string(camera_id) +
                       " has model BAL, which COLMAP's format cannot store");
    }
  }
  for (const auto& [image_id, image] : reconstruction.images()) {
    if (!image.registered) continue;
    if (image.name.empty() ||
        image.name.find_first_of("\r\n") != std::string::npos) {
      throw InputError(dir + ": image " + std::to_string(image_id) +
                       " has a name COLMAP cannot store (empty or with a "
                       "line break)");
    }
    if (!reconstruction.cameras().count(image.camera_id)) {
      throw InputError(dir + ": image " + std::to_string(image_id) +
                       " refers to missing camera " +
                       std::to_string(image.camera_id));
    }
  }
  std::error_code ec;
  std::filesystem::create_directories(dir, ec);
  if (ec) throw IoError(dir + ": cannot create folder: " + ec.message());
}

bool IsWritten(const Reconstruction& reconstruction, ImageId image_id) {
  const auto it = reconstruction.images().find(image_id);
  return it != reconstruction.images().end() && it->second.registered;
}

size_t NumWrittenElements(const Reconstruction& reconstruction,
                          const Point3D& point) {
  size_t n = 0;
  for (const TrackElement& el : point.track) {
    n += IsWritten(reconstruction, el.image_id);
  }
  return n;
}

std::array<double, 4> ColmapQuaternion(const Pose& pose) {
  // Ceres' conversion is exact near the identity, where going through a
  // rotation matrix would lose digits. q and -q are the same rotation.
  double q[4];
  ceres::AngleAxisToQuaternion(pose.angle_axis(), q);
  const double sign = q[0] < 0 ? -1.0 : 1.0;
  const double norm =
      std::sqrt(q[0] * q[0] + q[1] * q[1] + q[2] * q[2] + q[3] * q[3]);
  return {sign * q[0] / norm, sign * q[1] / norm, sign * q[2] / norm,
          sign * q[3] / norm};
}

}  // namespace vantage::io_internal
