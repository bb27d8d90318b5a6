// vantage export's files, read back by assimp's importers: the points (with
// their colours where the format has them) and one named frustum per
// registered image, in the axes asked for; and the refusals.
#include "io/export/scene_export.h"

#include <assimp/postprocess.h>
#include <assimp/scene.h>
#include <gtest/gtest.h>

#include <Eigen/Geometry>
#include <assimp/Importer.hpp>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <map>
#include <nlohmann/json.hpp>
#include <sstream>

#include "datasets/synthetic_scene.h"
#include "pipeline/base/error.h"
#include "tests/support/temp_dir_test.h"

namespace vantage {
namespace {

namespace fs = std::filesystem;

Reconstruction ColouredScene() {
  SyntheticSceneOptions options;
  options.num_cameras = 6;
  options.num_points = 400;
  options.model = CameraModelId::kSimpleRadial;
  options.seed = 11;
  Reconstruction model = SynthesizeScene(options).truth;
  uint8_t c = 0;
  for (auto& [id, point] : model.mutable_points()) {
    point.color = {c, static_cast<uint8_t>(255 - c),
                   static_cast<uint8_t>(c * 7)};
    ++c;
  }
  return model;
}

// Nodes of an imported scene by name, with their meshes.
void CollectNodes(const aiNode* node,
                  std::map<std::string, const aiNode*>* out) {
  (*out)[node->mName.C_Str()] = node;
  for (unsigned i = 0; i < node->mNumChildren; ++i) {
    CollectNodes(node->mChildren[i], out);
  }
}

const aiMesh* OnlyMesh(const aiScene* scene, const aiNode* node) {
  EXPECT_EQ(node->mNumMeshes, 1u) << node->mName.C_Str();
  return node->mNumMeshes == 1 ? scene->mMeshes[node->mMeshes[0]] : nullptr;
}

uint8_t Byte(float c) { return static_cast<uint8_t>(std::lround(c * 255)); }

class SceneExportTest : public TempDirTest {
 protected:
  const aiScene* Export(SceneFormat format, const std::string& name) {
    SceneExportOptions options;
    options.format = format;
    options.axes = axes_;
    summary_ = ExportScene(model_, (dir_ / name).string(), options);
    const aiScene* scene = importer_.ReadFile((dir_ / name).string(), 0);
    EXPECT_NE(scene, nullptr) << importer_.GetErrorString();
    return scene;
  }

  // The points mesh holds every point, moved by the axes, with its colour.
  void ExpectPoints(const aiMesh* mesh, size_t first_vertex = 0) {
    ASSERT_NE(mesh, nullptr);
    ASSERT_TRUE(mesh->HasVertexColors(0));
    size_t i = first_vertex;
    double worst = 0;
    int wrong_colours = 0;
    for (const auto& [id, point] : model_.points()) {
      const Eigen::Vector3d want = axes_ * point.xyz;
      const aiVector3D& got = mesh->mVertices[i];
      worst =
          std::max(worst, (want - Eigen::Vector3d(got.x, got.y, got.z)).norm());
      const aiColor4D& c = mesh->mColors[0][i];
      wrong_colours += Byte(c.r) != point.color[0] ||
                       Byte(c.g) != point.color[1] ||
                       Byte(c.b) != point.color[2];
      ++i;
    }
    EXPECT_LT(worst, 1e-4 * (1 + axes_.norm()));  // float coordinates
    EXPECT_EQ(wrong_colours, 0);
  }

  // A node "points" holding every point as a point primitive.
  void ExpectPointsNode(const aiScene* scene) {
    std::map<std::string, const aiNode*> nodes;
    CollectNodes(scene->mRootNode, &nodes);
    ASSERT_TRUE(nodes.count("points"));
    const aiMesh* points = OnlyMesh(scene, nodes["points"]);
    ASSERT_NE(points, nullptr);
    EXPECT_EQ(points->mNumVertices, model_.points().size());
    EXPECT_EQ(points->mPrimitiveTypes, aiPrimitiveType_POINT);
    ExpectPoints(points);
  }

  // One node per registered image under "cameras", named by the image,
  // holding its frustum as 8 line segments.
  void ExpectCameraNodes(const aiScene* scene) {
    std::map<std::string, const aiNode*> nodes;
    CollectNodes(scene->mRootNode, &nodes);
    for (const auto& [id, image] : model_.images()) {
      ASSERT_TRUE(nodes.count(image.name)) << image.name;
      const aiMesh* mesh = OnlyMesh(scene, nodes[image.name]);
      ASSERT_NE(mesh, nullptr);
      EXPECT_EQ(mesh->mNumFaces, 8u) << image.name;
      EXPECT_EQ(mesh->mPrimitiveTypes, aiPrimitiveType_LINE) << image.name;
    }
  }

  Reconstruction model_ = ColouredScene();
  // A rotation that is not the identity, so that the test sees it applied.
  Eigen::Matrix3d axes_ =
      Eigen::AngleAxisd(0.7, Eigen::Vector3d(1, 2, 3).normalized())
          .toRotationMatrix();
  SceneExportSummary summary_;
  Assimp::Importer importer_;
};

TEST_F(SceneExportTest, GlbAndGltfHoldPointsWithColoursAndNamedFrusta) {
  for (const auto& [format, name] :
       {std::pair{SceneFormat::kGlb, "scene.glb"},
        std::pair{SceneFormat::kGltf, "scene.gltf"}}) {
    SCOPED_TRACE(name);
    const aiScene* scene = Export(format, name);
    ASSERT_NE(scene, nullptr);
    EXPECT_EQ(summary_.points, model_.points().size());
    EXPECT_EQ(summary_.cameras, model_.images().size());
    EXPECT_EQ(scene->mNumMeshes, 1 + model_.images().size());
    std::map<std::string, const aiNode*> nodes;
    CollectNodes(scene->mRootNode, &nodes);
    ASSERT_TRUE(nodes.count("cameras"));
    EXPECT_EQ(nodes["cameras"]->mNumChildren, model_.images().size());
    ExpectPointsNode(scene);
    ExpectCameraNodes(scene);
  }
  // The .gltf's buffer went into place beside it under the name it uses.
  EXPECT_TRUE(fs::exists(dir_ / "scene.bin"));
  EXPECT_EQ(summary_.files.size(), 2u);
}

TEST_F(SceneExportTest, ObjHoldsPointsAsPElementsAndFrustaAsGroups) {
  const aiScene* scene = Export(SceneFormat::kObj, "scene.obj");
  ASSERT_NE(scene, nullptr);
  ExpectPointsNode(scene);
  ExpectCameraNodes(scene);
}

TEST_F(SceneExportTest, PlyIsOneMeshOfPointFacesAndFrustumTriangles) {
  const aiScene* scene = Export(SceneFormat::kPly, "scene.ply");
  ASSERT_NE(scene, nullptr);
  ASSERT_EQ(scene->mNumMeshes, 1u);  // PLY has no nodes
  const aiMesh* mesh = scene->mMeshes[0];
  const size_t n = model_.points().size(), k = model_.images().size();
  EXPECT_EQ(mesh->mNumVertices, n + 5 * k);
  EXPECT_EQ(mesh->mNumFaces, n + 6 * k);
  EXPECT_EQ(mesh->mPrimitiveTypes,
            aiPrimitiveType_POINT | aiPrimitiveType_TRIANGLE);
  ExpectPoints(mesh);  // every byte value comes back exactly
  const aiColor4D& frustum = mesh->mColors[0][n];
  EXPECT_EQ(Byte(frustum.r), 255);
  EXPECT_EQ(Byte(frustum.g), 0);
}

TEST_F(SceneExportTest, StlHoldsTheFrustaOnlyAndSaysSo) {
  const aiScene* scene = Export(SceneFormat::kStl, "scene.stl");
  ASSERT_NE(scene, nullptr);
  EXPECT_EQ(summary_.points, 0u);
  EXPECT_EQ(summary_.cameras, model_.images().size());
  size_t triangles = 0;
  for (unsigned m = 0; m < scene->mNumMeshes; ++m) {
    EXPECT_EQ(scene->mMeshes[m]->mPrimitiveTypes, aiPrimitiveType_TRIANGLE);
    triangles += scene->mMeshes[m]->mNumFaces;
  }
  EXPECT_EQ(triangles, 6 * model_.images().size());
}

TEST_F(SceneExportTest, RefusesWhatItCannotWriteAndLeavesNothing) {
  SceneExportOptions options;
  EXPECT_THROW(
      ExportScene(model_, (dir_ / "missing" / "scene.glb").string(), options),
      InputError);
  Reconstruction empty;
  try {
    ExportScene(empty, (dir_ / "empty.glb").string(), options);
    ADD_FAILURE() << "an empty model was exported";
  } catch (const InputError& e) {
    EXPECT_NE(std::string(e.what()).find("empty.glb"), std::string::npos);
  }
  // A model of points alone has nothing an STL can hold.
  Reconstruction points_only;
  Point3D point;
  points_only.AddPoint(point);
  options.format = SceneFormat::kStl;
  EXPECT_THROW(
      ExportScene(points_only, (dir_ / "points.stl").string(), options),
      InputError);
  EXPECT_TRUE(fs::is_empty(dir_));  // no staging folder, no partial file
}

// Blender on PATH (Debian's `blender`), or empty.
std::string FindBlender() {
  const char* path = std::getenv("PATH");
  std::istringstream dirs(path ? path : "");
  for (std::string dir; std::getline(dirs, dir, ':');) {
    const fs::path candidate = fs::path(dir) / "blender";
    if (access(candidate.c_str(), X_OK) == 0) return candidate.string();
  }
  return "";
}

// A second reader that shares no code with assimp: Blender 3.4's glTF
// importer sees the same points and named frusta.
TEST_F(SceneExportTest, BlenderReadsTheGlbWithTheSamePointsAndCameras) {
  const std::string blender = FindBlender();
  if (blender.empty()) {
    GTEST_SKIP() << "blender is not installed (apt-get install blender, "
                    "~70 MB): the glb was not opened in Blender";
  }
  SceneExportOptions options;
  const fs::path glb = dir_ / "scene.glb";
  ExportScene(model_, glb.string(), options);
  const std::string command =
      "'" + blender + "' -b --factory-startup -noaudio --python '" +
      VANTAGE_BLENDER_READER + "' -- '" + glb.string() + "' 2>&1";
  FILE* pipe = popen(command.c_str(), "r");
  ASSERT_NE(pipe, nullptr);
  std::string output;
  char buffer[4096];
  while (fgets(buffer, sizeof buffer, pipe)) output += buffer;
  pclose(pipe);
  const std::string marker = "VANTAGE_JSON ";
  const size_t at = output.find(marker);
  ASSERT_NE(at, std::string::npos) << output;
  const auto objects = nlohmann::json::parse(output.substr(
      at + marker.size(), output.find('\n', at) - at - marker.size()));
  std::map<std::string, nlohmann::json> by_name;
  for (const auto& o : objects) by_name[o["name"]] = o;
  ASSERT_TRUE(by_name.count("points")) << objects.dump(1);
  EXPECT_EQ(by_name["points"]["vertices"], model_.points().size());
  EXPECT_EQ(by_name["points"]["edges"], 0);
  EXPECT_TRUE(by_name["points"]["colours"].get<bool>());
  size_t cameras = 0;
  for (const auto& [id, image] : model_.images()) {
    ASSERT_TRUE(by_name.count(image.name)) << image.name;
    const nlohmann::json& o = by_name[image.name];
    EXPECT_EQ(o["parent"], "cameras");
    EXPECT_EQ(o["vertices"], 5);
    EXPECT_EQ(o["edges"], 8);
    ++cameras;
  }
  std::cout << "Blender: points " << by_name["points"]["vertices"] << ", "
            << cameras << " camera objects\n";
}

TEST(UprightAxes, TurnsUpToPlusYAndTheViewingDirectionToMinusZ) {
  const Eigen::Vector3d up = Eigen::Vector3d(0.1, -1, 0.2).normalized();
  const Eigen::Vector3d forward(0.3, 0.2, 1);  // not at right angles to up
  const Eigen::Matrix3d axes = UprightAxes(up, forward);
  EXPECT_LT((axes * axes.transpose() - Eigen::Matrix3d::Identity()).norm(),
            1e-12);
  EXPECT_NEAR(axes.determinant(), 1, 1e-12);
  EXPECT_LT((axes * up - Eigen::Vector3d::UnitY()).norm(), 1e-12);
  const Eigen::Vector3d f = axes * forward;
  EXPECT_NEAR(f.x(), 0, 1e-12);
  EXPECT_LT(f.z(), 0);
}

TEST(SceneFormats, NamesAreTheExtensionsInAnyCase) {
  EXPECT_EQ(SceneFormatFromName("GLB"), SceneFormat::kGlb);
  EXPECT_EQ(SceneFormatFromName("stl"), SceneFormat::kStl);
  EXPECT_FALSE(SceneFormatFromName("fbx").has_value());
}

}  // namespace
}  // namespace vantage
