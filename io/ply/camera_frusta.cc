#include "io/ply/camera_frusta.h"

#include <algorithm>
#include <cmath>
#include <vector>

#include "pipeline/base/error.h"

namespace vantage {
namespace {

constexpr std::array<uint8_t, 3> kFrustumColour{{255, 0, 0}};

// Side faces (apex 0 with corners 1..4 in image order TL, TR, BR, BL) and
// the base. In the camera frame (x right, y down, z forward) these orders
// give outward normals; a rotation keeps them so.
constexpr uint32_t kFaces[6][3] = {{0, 2, 1}, {0, 3, 2}, {0, 4, 3},
                                   {0, 1, 4}, {1, 2, 3}, {1, 3, 4}};

double Median(std::vector<double> values) {
  std::nth_element(values.begin(), values.begin() + values.size() / 2,
                   values.end());
  return values[values.size() / 2];
}

// Diagonal of the box between the 5th and 95th percentiles of the points
// on each axis: the extent of the scene without its stray points.
double RobustPointExtent(const Reconstruction& reconstruction) {
  const size_t n = reconstruction.points().size();
  if (n < 2) return 0;
  Eigen::Vector3d low, high;
  std::vector<double> values;
  values.reserve(n);
  for (int axis = 0; axis < 3; ++axis) {
    values.clear();
    for (const auto& [id, point] : reconstruction.points()) {
      values.push_back(point.xyz[axis]);
    }
    const size_t lo = n / 20, hi = n - 1 - n / 20;
    std::nth_element(values.begin(), values.begin() + lo, values.end());
    low[axis] = values[lo];
    std::nth_element(values.begin(), values.begin() + hi, values.end());
    high[axis] = values[hi];
  }
  return (high - low).norm();
}

std::vector<const Image*> RegisteredImages(
    const Reconstruction& reconstruction) {
  std::vector<const Image*> images;
  for (const auto& [id, image] : reconstruction.images()) {
    if (image.registered) images.push_back(&image);
  }
  return images;
}

// Appends the frusta to `mesh`; the vertex indices start after the
// vertices already in it.
void AppendFrusta(const Reconstruction& reconstruction, double size,
                  ColouredMesh* mesh) {
  if (!(size > 0) || !std::isfinite(size)) {
    throw InputError("frustum size must be a positive number, got " +
                     std::to_string(size));
  }
  for (const Image* image : RegisteredImages(reconstruction)) {
    const Camera& camera = reconstruction.camera(image->camera_id);
    if (camera.width <= 0 || camera.height <= 0 ||
        camera.model == CameraModelId::kBal) {
      throw InputError("camera " + std::to_string(camera.camera_id) +
                       " has no image size to draw a frustum from");
    }
    const Eigen::Matrix3d r = image->pose.Rotation();
    const Eigen::Vector3d t = image->pose.Translation();
    const uint32_t first = static_cast<uint32_t>(mesh->vertices.size());
    mesh->vertices.push_back(image->pose.Center().cast<float>());
    const double w = camera.width, h = camera.height;
    const Eigen::Vector2d corners[4] = {{0, 0}, {w, 0}, {w, h}, {0, h}};
    for (const Eigen::Vector2d& corner : corners) {
      const Eigen::Vector2d uv =
          PixelToNormalized(camera.model, camera.params.data(), corner);
      const Eigen::Vector3d in_camera(size * uv.x(), size * uv.y(), size);
      mesh->vertices.push_back((r.transpose() * (in_camera - t)).cast<float>());
    }
    for (int k = 0; k < 5; ++k) mesh->colours.push_back(kFrustumColour);
    for (const auto& face : kFaces) {
      mesh->triangles.push_back(
          {first + face[0], first + face[1], first + face[2]});
    }
  }
}

// The frusta code has no file name to put in its messages; add it here.
template <typename Build>
ColouredMesh BuildFor(const std::string& path, Build build) {
  try {
    return build();
  } catch (const InputError& e) {
    throw InputError(path + ": " + e.what());
  }
}

}  // namespace

double DefaultFrustumSize(const Reconstruction& reconstruction) {
  std::vector<Eigen::Vector3d> centres;
  for (const Image* image : RegisteredImages(reconstruction)) {
    centres.push_back(image->pose.Center());
  }
  double extent = 0;
  std::vector<double> nearest;
  for (size_t i = 0; i < centres.size(); ++i) {
    double best = INFINITY;
    for (size_t j = 0; j < centres.size(); ++j) {
      if (i == j) continue;
      const double d = (centres[i] - centres[j]).norm();
      extent = std::max(extent, d);
      best = std::min(best, d);
    }
    if (std::isfinite(best)) nearest.push_back(best);
  }
  if (!(extent > 0)) extent = RobustPointExtent(reconstruction);
  if (!(extent > 0) || !std::isfinite(extent)) return 1.0;
  double size = 0.05 * extent;
  if (!nearest.empty()) {
    const double spacing = Median(nearest);
    if (spacing > 0) size = std::min(size, spacing);
  }
  return size;
}

ColouredMesh CameraFrustaMesh(const Reconstruction& reconstruction,
                              double size) {
  ColouredMesh mesh;
  AppendFrusta(reconstruction, size, &mesh);
  return mesh;
}

void WriteCameraFrustaPly(const Reconstruction& reconstruction, double size,
                          const std::string& path) {
  WriteMeshPly(
      BuildFor(path, [&] { return CameraFrustaMesh(reconstruction, size); }),
      path);
}

void WritePointsAndCamerasPly(const Reconstruction& reconstruction, double size,
                              const std::string& path) {
  const ColouredMesh mesh = BuildFor(path, [&] {
    ColouredMesh m;
    for (const auto& [id, point] : reconstruction.points()) {
      m.vertices.push_back(point.xyz.cast<float>());
      m.colours.push_back(point.color);
    }
    AppendFrusta(reconstruction, size, &m);
    return m;
  });
  WriteMeshPly(mesh, path);
}

}  // namespace vantage
