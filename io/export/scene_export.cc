#include "io/export/scene_export.h"

#include <unistd.h>

#include <Eigen/Geometry>
#include <algorithm>
#include <assimp/Exporter.hpp>
#include <cctype>
#include <filesystem>
#include <system_error>

#include "io/export/assimp_scene.h"
#include "io/ply/camera_frusta.h"
#include "pipeline/base/error.h"

namespace vantage {
namespace {

namespace fs = std::filesystem;
using export_internal::Frustum;
using export_internal::SceneContent;

SceneContent ContentOf(const Reconstruction& model,
                       const SceneExportOptions& options) {
  SceneContent content;
  const Eigen::Matrix3f axes = options.axes.cast<float>();
  for (const auto& [id, point] : model.points()) {
    content.points.push_back(axes * point.xyz.cast<float>());
    content.colours.push_back(point.color);
  }
  if (model.NumRegisteredImages() == 0) return content;
  const double size = options.frustum_size > 0 ? options.frustum_size
                                               : DefaultFrustumSize(model);
  // Five vertices per registered image, in image id order.
  const ColouredMesh mesh = CameraFrustaMesh(model, size);
  size_t v = 0;
  for (const auto& [id, image] : model.images()) {
    if (!image.registered) continue;
    Frustum frustum;
    frustum.name = image.name;
    for (Eigen::Vector3f& corner : frustum.apex_and_corners) {
      corner = axes * mesh.vertices[v++];
    }
    content.frusta.push_back(std::move(frustum));
  }
  return content;
}

// Files appear complete or not at all: assimp writes into a staging
// folder beside the target (for gltf, the .gltf and the .bin it names),
// whose files are then renamed into place, the main file last.
std::vector<std::string> WriteThroughStaging(const aiScene& scene,
                                             const SceneFormatInfo& format,
                                             const fs::path& path) {
  std::error_code ec;
  const fs::path folder =
      path.parent_path().empty() ? fs::path(".") : path.parent_path();
  if (!fs::is_directory(folder, ec)) {
    throw InputError(path.string() + ": folder " + folder.string() +
                     " does not exist");
  }
  const fs::path staging = folder / (path.filename().string() + ".partial-" +
                                     std::to_string(getpid()));
  fs::remove_all(staging, ec);
  if (!fs::create_directory(staging, ec)) {
    throw InputError(path.string() + ": cannot create " + staging.string() +
                     ": " + ec.message());
  }
  struct Cleanup {
    fs::path dir;
    ~Cleanup() {
      std::error_code ignored;
      fs::remove_all(dir, ignored);
    }
  } cleanup{staging};

  Assimp::Exporter exporter;
  const fs::path staged = staging / path.filename();
  if (exporter.Export(&scene, format.assimp_id, staged.string(), 0) !=
      AI_SUCCESS) {
    throw InputError(path.string() + ": assimp cannot write " + format.name +
                     ": " + exporter.GetErrorString());
  }
  std::vector<fs::path> written;
  for (const fs::directory_entry& entry : fs::directory_iterator(staging)) {
    if (entry.path().filename() != path.filename()) {
      written.push_back(entry.path());
    }
  }
  std::sort(written.begin(), written.end());
  written.push_back(staged);
  std::vector<std::string> files;
  for (const fs::path& file : written) {
    const fs::path target = folder / file.filename();
    fs::rename(file, target, ec);
    if (ec) {
      throw InputError(target.string() + ": cannot write: " + ec.message());
    }
    files.push_back(target.string());
  }
  return files;
}

}  // namespace

const std::vector<SceneFormatInfo>& SceneFormats() {
  static const std::vector<SceneFormatInfo> formats = {
      {SceneFormat::kGlb, "glb", "glb2", true, true},
      {SceneFormat::kGltf, "gltf", "gltf2", true, true},
      {SceneFormat::kObj, "obj", "obj", true, true},
      {SceneFormat::kPly, "ply", "ply", true, false},
      {SceneFormat::kStl, "stl", "stlb", false, false},
  };
  return formats;
}

const SceneFormatInfo& FormatInfo(SceneFormat format) {
  for (const SceneFormatInfo& info : SceneFormats()) {
    if (info.format == format) return info;
  }
  return SceneFormats().front();
}

std::optional<SceneFormat> SceneFormatFromName(const std::string& name) {
  std::string lower = name;
  std::transform(lower.begin(), lower.end(), lower.begin(),
                 [](unsigned char c) { return std::tolower(c); });
  for (const SceneFormatInfo& info : SceneFormats()) {
    if (lower == info.name) return info.format;
  }
  return std::nullopt;
}

Eigen::Matrix3d UprightAxes(const Eigen::Vector3d& up,
                            const Eigen::Vector3d& forward) {
  const Eigen::Vector3d y = up.normalized();
  const Eigen::Vector3d z = -(forward - forward.dot(y) * y).normalized();
  Eigen::Matrix3d axes;
  axes.row(0) = y.cross(z).transpose();  // right-handed: x = y x z
  axes.row(1) = y.transpose();
  axes.row(2) = z.transpose();
  return axes;
}

SceneExportSummary ExportScene(const Reconstruction& model,
                               const std::string& path,
                               const SceneExportOptions& options) {
  const SceneFormatInfo& format = FormatInfo(options.format);
  const SceneContent content = ContentOf(model, options);
  if (content.frusta.empty() && (content.points.empty() || !format.points)) {
    throw InputError(
        path + ": nothing to write: the model has " +
        std::to_string(content.points.size()) + " points and " +
        std::to_string(content.frusta.size()) + " registered images" +
        (format.points
             ? ""
             : ", and " + std::string(format.name) + " holds no points"));
  }
  const std::unique_ptr<aiScene> scene =
      export_internal::BuildAssimpScene(content, format);
  SceneExportSummary summary;
  summary.points = format.points ? content.points.size() : 0;
  summary.cameras = content.frusta.size();
  summary.files = WriteThroughStaging(*scene, format, fs::path(path));
  return summary;
}

}  // namespace vantage
