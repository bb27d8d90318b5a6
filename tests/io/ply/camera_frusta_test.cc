#include "io/ply/camera_frusta.h"

#include <assimp/postprocess.h>
#include <assimp/scene.h>
#include <gtest/gtest.h>

#include <Eigen/Geometry>
#include <assimp/Importer.hpp>
#include <cmath>
#include <cstring>
#include <string>

#include "datasets/synthetic_scene.h"
#include "io/ply/ply_io.h"
#include "pipeline/base/error.h"
#include "tests/support/temp_dir_test.h"

namespace vantage {
namespace {

Reconstruction Scene(CameraModelId model, int cameras = 8) {
  SyntheticSceneOptions options;
  options.num_cameras = cameras;
  options.num_points = 400;
  options.model = model;
  options.seed = 3;
  return SynthesizeScene(options).truth;
}

// Cameras on the x axis, `spacing` apart, looking down +z.
Reconstruction CamerasOnALine(int n, double spacing) {
  Reconstruction r;
  Camera camera;
  camera.model = CameraModelId::kPinhole;
  camera.width = 640;
  camera.height = 480;
  camera.params = {500, 500, 320, 240};
  const CameraId camera_id = r.AddCamera(camera);
  for (int i = 0; i < n; ++i) {
    Image image;
    image.name = std::to_string(i) + ".jpg";
    image.camera_id = camera_id;
    image.pose.translation()[0] = -spacing * i;  // centre (spacing i, 0, 0)
    r.AddImage(image);
  }
  return r;
}

TEST(CameraFrustaTest, PyramidsStandOnTheImageCornersAtDepthSize) {
  for (CameraModelId model :
       {CameraModelId::kPinhole, CameraModelId::kRadial}) {
    SCOPED_TRACE(ModelInfo(model).name);
    const Reconstruction r = Scene(model);
    const double size = 0.4;
    const ColouredMesh mesh = CameraFrustaMesh(r, size);
    ASSERT_EQ(mesh.vertices.size(), 5 * r.images().size());
    ASSERT_EQ(mesh.colours.size(), mesh.vertices.size());
    ASSERT_EQ(mesh.triangles.size(), 6 * r.images().size());
    size_t i = 0;
    for (const auto& [id, image] : r.images()) {
      const Camera& camera = r.camera(image.camera_id);
      const Eigen::Vector3f* v = &mesh.vertices[5 * i];
      EXPECT_LT((v[0].cast<double>() - image.pose.Center()).norm(), 1e-5);
      const Eigen::Vector2d corners[4] = {{0, 0},
                                          {camera.width, 0},
                                          {camera.width, camera.height},
                                          {0, camera.height}};
      for (int k = 0; k < 4; ++k) {
        const Eigen::Vector3d world = v[1 + k].cast<double>();
        EXPECT_NEAR(image.pose.Apply(world).z(), size, 1e-5);
        const auto pixel = r.Project(image, world);
        ASSERT_TRUE(pixel.has_value());
        // Float vertices: about 1e-7 relative, a few hundredths of a pixel.
        EXPECT_LT((*pixel - corners[k]).norm(), 0.05) << "corner " << k;
      }
      // Every face points away from the frustum's centroid.
      Eigen::Vector3f centroid = Eigen::Vector3f::Zero();
      for (int k = 0; k < 5; ++k) centroid += v[k] / 5;
      for (int f = 0; f < 6; ++f) {
        const auto& t = mesh.triangles[6 * i + f];
        for (uint32_t index : t) {
          EXPECT_GE(index, 5 * i);
          EXPECT_LT(index, 5 * i + 5);
        }
        const Eigen::Vector3f a = mesh.vertices[t[0]], b = mesh.vertices[t[1]],
                              c = mesh.vertices[t[2]];
        const Eigen::Vector3f normal = (b - a).cross(c - a);
        EXPECT_GT(normal.dot((a + b + c) / 3 - centroid), 0) << "face " << f;
      }
      ++i;
    }
  }
}

TEST(CameraFrustaTest, UnregisteredImagesAndSizelessCamerasAreHandled) {
  Reconstruction r = Scene(CameraModelId::kPinhole, 5);
  r.mutable_images().begin()->second.registered = false;
  EXPECT_EQ(CameraFrustaMesh(r, 1).vertices.size(), 5u * 4);
  // A camera used only by the unregistered image is never looked at.
  r.mutable_cameras().at(r.images().begin()->second.camera_id).width = 0;
  EXPECT_EQ(CameraFrustaMesh(r, 1).vertices.size(), 5u * 4);
  r.mutable_cameras().at(r.images().rbegin()->second.camera_id).height = 0;
  EXPECT_THROW(CameraFrustaMesh(r, 1), InputError);
  EXPECT_THROW(CameraFrustaMesh(Scene(CameraModelId::kPinhole, 5), 0),
               InputError);
}

TEST(CameraFrustaTest, DefaultSizeFollowsExtentAndSpacing) {
  // 10 cameras 1 apart: 5% of the extent (9) is below the spacing.
  EXPECT_DOUBLE_EQ(DefaultFrustumSize(CamerasOnALine(10, 1.0)), 0.45);
  // 41 cameras: 5% of 40 would be 2, more than the spacing of 1.
  EXPECT_DOUBLE_EQ(DefaultFrustumSize(CamerasOnALine(41, 1.0)), 1.0);
  EXPECT_DOUBLE_EQ(DefaultFrustumSize(CamerasOnALine(10, 0.01)), 0.0045);
  // One camera: the points give the scale; none at all: 1.
  Reconstruction one = CamerasOnALine(1, 1.0);
  for (int i = 0; i <= 100; ++i) {
    Point3D p;
    p.xyz = {0.1 * i, 0, 5};
    one.AddPoint(p);
  }
  EXPECT_NEAR(DefaultFrustumSize(one), 0.05 * 9.0, 1e-12);
  EXPECT_EQ(DefaultFrustumSize(Reconstruction()), 1.0);
}

class CameraFrustaFileTest : public TempDirTest {};

// assimp 5.2 drops the first body byte of a binary PLY when it is '\n'
// (see ply_io.cc); the scenes used here must not start with one, or the
// independent reader would be the one at fault.
void ExpectFirstByteIsNotNewline(const Eigen::Vector3f& first_vertex) {
  unsigned char bytes[4];
  std::memcpy(bytes, &first_vertex.x(), 4);
  ASSERT_NE(bytes[0], '\n');
}

TEST_F(CameraFrustaFileTest, FrustaFileReadsBackWithOursAndAssimp) {
  const Reconstruction r = Scene(CameraModelId::kSimpleRadial);
  const std::string path = (dir_ / "cameras.ply").string();
  const double size = DefaultFrustumSize(r);
  const ColouredMesh mesh = CameraFrustaMesh(r, size);
  ExpectFirstByteIsNotNewline(mesh.vertices[0]);
  WriteCameraFrustaPly(r, size, path);
  EXPECT_FALSE(std::filesystem::exists(path + ".tmp"));

  const PointCloud ours = ReadPly(path);
  ASSERT_EQ(ours.xyz.size(), 5 * r.images().size());
  for (size_t i = 0; i < ours.xyz.size(); ++i) {
    EXPECT_EQ(ours.xyz[i], mesh.vertices[i]);
    EXPECT_EQ(ours.rgb[i], (std::array<uint8_t, 3>{{255, 0, 0}}));
  }

  Assimp::Importer importer;
  const aiScene* scene = importer.ReadFile(path, 0);
  ASSERT_NE(scene, nullptr) << importer.GetErrorString();
  ASSERT_EQ(scene->mNumMeshes, 1u);
  const aiMesh* imported = scene->mMeshes[0];
  EXPECT_EQ(imported->mNumFaces, 6 * r.images().size());
  EXPECT_EQ(imported->mNumVertices, 5 * r.images().size());
  for (unsigned f = 0; f < imported->mNumFaces; ++f) {
    ASSERT_EQ(imported->mFaces[f].mNumIndices, 3u);
    for (int k = 0; k < 3; ++k) {
      const aiVector3D& v =
          imported->mVertices[imported->mFaces[f].mIndices[k]];
      const Eigen::Vector3f& expected = mesh.vertices[mesh.triangles[f][k]];
      EXPECT_EQ(Eigen::Vector3f(v.x, v.y, v.z), expected) << "face " << f;
    }
  }
}

TEST_F(CameraFrustaFileTest, PointsAndCamerasShareOneFile) {
  const Reconstruction r = Scene(CameraModelId::kPinhole);
  const std::string path = (dir_ / "scene.ply").string();
  WritePointsAndCamerasPly(r, 0.5, path);
  const size_t num_points = r.points().size();
  const size_t num_cameras = r.images().size();

  const PointCloud ours = ReadPly(path);
  ASSERT_EQ(ours.xyz.size(), num_points + 5 * num_cameras);
  size_t i = 0;
  for (const auto& [id, point] : r.points()) {
    EXPECT_EQ(ours.xyz[i], point.xyz.cast<float>());
    EXPECT_EQ(ours.rgb[i], point.color);
    ++i;
  }
  const ColouredMesh frusta = CameraFrustaMesh(r, 0.5);
  for (size_t k = 0; k < frusta.vertices.size(); ++k) {
    EXPECT_EQ(ours.xyz[num_points + k], frusta.vertices[k]);
  }

  ExpectFirstByteIsNotNewline(ours.xyz[0]);
  Assimp::Importer importer;
  const aiScene* scene = importer.ReadFile(path, 0);
  ASSERT_NE(scene, nullptr) << importer.GetErrorString();
  ASSERT_EQ(scene->mNumMeshes, 1u);
  const aiMesh* imported = scene->mMeshes[0];
  EXPECT_EQ(imported->mNumFaces, 6 * num_cameras);
  EXPECT_EQ(imported->mNumVertices, num_points + 5 * num_cameras);
}

}  // namespace
}  // namespace vantage
