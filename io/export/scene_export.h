// `vantage export`: a reconstruction's points and camera frusta in the
// formats other programs open (Blender, MeshLab, three.js and game
// engines through glTF), every file written by assimp 5.2.
//
// The scene: a node "points" holding one mesh of point primitives with
// vertex colours, and a node "cameras" holding one node per registered
// image, named by the image, with its frustum (apex at the camera centre,
// base at `frustum_size` in front through the image corners, as
// cameras.ply) as line segments. What each format can hold:
//
//   glb, gltf  all of it: POINTS with COLOR_0, LINES, the named nodes
//   obj        all of it: `p` and `l` elements, colours as `v x y z r g b`
//              (an extension most readers take), one `g` group per node
//   ply        one mesh, no nodes: points as one-index faces (assimp
//              exports no face-less vertices), frusta as triangles, colours
//              as uchar; ASCII, since assimp's binary PLY exporter writes
//              colours as floats while declaring uchar
//   stl        triangles only: the frusta as triangles; no points (STL has
//              no points, and assimp would write them as broken facets)
//
// Units are the model's (structure from motion fixes no scale: a model
// aligned to ground truth is in its units; glTF readers take them as
// metres). Coordinates are multiplied by `axes` (a rotation) on the way
// out.
#pragma once

#include <Eigen/Core>
#include <optional>
#include <string>
#include <vector>

#include "pipeline/model/reconstruction.h"

namespace vantage {

enum class SceneFormat { kGlb, kGltf, kObj, kPly, kStl };

struct SceneFormatInfo {
  SceneFormat format;
  const char* name;       // as given to --format, and the file extension
  const char* assimp_id;  // assimp's exporter
  bool points;            // can hold point primitives
  bool lines;             // can hold line primitives (else triangles)
};

const std::vector<SceneFormatInfo>& SceneFormats();
const SceneFormatInfo& FormatInfo(SceneFormat format);
// "glb", ... (any case); nullopt for another name.
std::optional<SceneFormat> SceneFormatFromName(const std::string& name);

struct SceneExportOptions {
  SceneFormat format = SceneFormat::kGlb;
  Eigen::Matrix3d axes = Eigen::Matrix3d::Identity();  // model -> file
  double frustum_size = 0;  // > 0, or 0 for DefaultFrustumSize
};

struct SceneExportSummary {
  size_t points = 0;   // points written (0 where the format has none)
  size_t cameras = 0;  // frusta written
  std::vector<std::string> files;  // written (gltf: the .gltf and its .bin)
};

// Writes `path` (and, for gltf, PATH's stem + ".bin" beside it): files
// appear complete or not at all. Throws InputError for a model with
// neither points nor registered images, a BAL camera, or a file that
// assimp cannot write, naming `path`.
SceneExportSummary ExportScene(const Reconstruction& model,
                               const std::string& path,
                               const SceneExportOptions& options);

// The rotation that makes the model upright in glTF's convention: `up`
// becomes +Y and `forward` (the way the cameras look, at right angles to
// up) becomes -Z, so that a viewer's default camera, which looks down -Z,
// sees the scene from the cameras' side.
Eigen::Matrix3d UprightAxes(const Eigen::Vector3d& up,
                            const Eigen::Vector3d& forward);

}  // namespace vantage
