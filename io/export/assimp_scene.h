// The assimp scene of `vantage export` (scene_export.h says what goes in
// it and how each format holds it). Private to io/export/.
#pragma once

#include <assimp/scene.h>

#include <Eigen/Core>
#include <array>
#include <memory>
#include <string>
#include <vector>

#include "io/export/scene_export.h"

namespace vantage::export_internal {

struct Frustum {
  std::string name;                                 // the image's name
  std::array<Eigen::Vector3f, 5> apex_and_corners;  // as CameraFrustaMesh
};

struct SceneContent {
  std::vector<Eigen::Vector3f> points;
  std::vector<std::array<uint8_t, 3>> colours;  // one per point
  std::vector<Frustum> frusta;
};

// The scene for `format`: points only where it holds them, frusta as
// lines or as triangles.
std::unique_ptr<aiScene> BuildAssimpScene(const SceneContent& content,
                                          const SceneFormatInfo& format);

}  // namespace vantage::export_internal
