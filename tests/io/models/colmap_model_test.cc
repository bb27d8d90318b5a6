#include "io/models/colmap_model.h"

#include <gtest/gtest.h>

#include <Eigen/Geometry>
#include <algorithm>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <iterator>
#include <random>
#include <sstream>
#include <string>
#include <vector>

#include "datasets/synthetic_scene.h"
#include "pipeline/base/error.h"
#include "tests/support/temp_dir_test.h"

namespace vantage {
namespace {

namespace fs = std::filesystem;

// A synthetic street scene with the untidiness of a real model: features
// with no 3D point, deleted points (gaps in the ids), colours and errors
// of every kind, and a pose with qw < 0 before normalisation.
Reconstruction MessyModel(CameraModelId model) {
  SyntheticSceneOptions options;
  options.num_cameras = 6;
  options.num_points = 300;
  options.model = model;
  options.seed = 11;
  Reconstruction r = SynthesizeScene(options).truth;
  std::mt19937 rng(5);
  std::uniform_real_distribution<double> pixel(0, 1000);
  for (auto& [id, image] : r.mutable_images()) {
    for (int k = 0; k < 25; ++k) {
      r.AddObservation(id, {pixel(rng), pixel(rng)}, kNoPoint3D);
    }
  }
  std::vector<Point3DId> ids;
  for (const auto& [id, point] : r.points()) ids.push_back(id);
  for (size_t i = 0; i < ids.size(); i += 7) r.DeletePoint(ids[i]);
  int i = 0;
  for (auto& [id, point] : r.mutable_points()) {
    point.color = {static_cast<uint8_t>(i), static_cast<uint8_t>(255 - i),
                   static_cast<uint8_t>(i * 37)};
    point.error = i % 5 == 0 ? -1.0 : 0.1 + 1e-3 * i;
    ++i;
  }
  // An angle above pi: its quaternion has qw < 0 and must be flipped.
  Pose& pose = r.mutable_images().begin()->second.pose;
  pose.angle_axis()[0] = 0;
  pose.angle_axis()[1] = 0;
  pose.angle_axis()[2] = 4.0;
  return r;
}

// Compares `read` with `original`, whose points map to the read ones in
// id order (ReadColmapText renumbers points in file order).
void ExpectSameModel(const Reconstruction& original,
                     const Reconstruction& read) {
  ASSERT_EQ(original.cameras().size(), read.cameras().size());
  for (const auto& [id, camera] : original.cameras()) {
    ASSERT_TRUE(read.cameras().count(id)) << "camera " << id;
    const Camera& other = read.camera(id);
    EXPECT_EQ(camera.model, other.model);
    EXPECT_EQ(camera.width, other.width);
    EXPECT_EQ(camera.height, other.height);
    EXPECT_EQ(camera.params, other.params);  // 17 digits: exact
  }
  std::map<Point3DId, Point3DId> point_map;
  ASSERT_EQ(original.points().size(), read.points().size());
  for (auto a = original.points().begin(), b = read.points().begin();
       a != original.points().end(); ++a, ++b) {
    point_map[a->first] = b->first;
    EXPECT_EQ(a->second.xyz, b->second.xyz);
    EXPECT_EQ(a->second.color, b->second.color);
    EXPECT_EQ(a->second.error, b->second.error);
    ASSERT_EQ(a->second.track.size(), b->second.track.size());
    for (size_t k = 0; k < a->second.track.size(); ++k) {
      EXPECT_EQ(a->second.track[k].image_id, b->second.track[k].image_id);
      EXPECT_EQ(a->second.track[k].point2d_idx, b->second.track[k].point2d_idx);
    }
  }
  ASSERT_EQ(original.images().size(), read.images().size());
  for (const auto& [id, image] : original.images()) {
    ASSERT_TRUE(read.images().count(id)) << "image " << id;
    const Image& other = read.image(id);
    EXPECT_EQ(image.name, other.name);
    EXPECT_EQ(image.camera_id, other.camera_id);
    EXPECT_TRUE(other.registered);
    EXPECT_LT((image.pose.Rotation() - other.pose.Rotation()).norm(), 1e-12)
        << image.name;
    EXPECT_LT((image.pose.Translation() - other.pose.Translation()).norm(),
              1e-12)
        << image.name;
    ASSERT_EQ(image.observations.size(), other.observations.size());
    for (size_t k = 0; k < image.observations.size(); ++k) {
      const Observation& a = image.observations[k];
      const Observation& b = other.observations[k];
      EXPECT_EQ(a.xy, b.xy);
      EXPECT_EQ(a.HasPoint3D(), b.HasPoint3D());
      if (a.HasPoint3D()) {
        EXPECT_EQ(point_map.at(a.point3d_id), b.point3d_id);
      }
    }
  }
}

using ColmapModelTest = TempDirTest;

TEST_F(ColmapModelTest, RoundTripKeepsEverythingForEachModel) {
  for (CameraModelId model :
       {CameraModelId::kPinhole, CameraModelId::kSimpleRadial,
        CameraModelId::kRadial}) {
    SCOPED_TRACE(ModelInfo(model).name);
    const Reconstruction original = MessyModel(model);
    const fs::path out = dir_ / ModelInfo(model).name;
    WriteColmapText(original, out.string());
    for (const char* file : {"cameras.txt", "images.txt", "points3D.txt"}) {
      EXPECT_TRUE(fs::exists(out / file)) << file;
      EXPECT_FALSE(fs::exists(out / (std::string(file) + ".tmp"))) << file;
    }
    ExpectSameModel(original, ReadColmapText(out.string()));
  }
}

TEST_F(ColmapModelTest, WritesColmapLayoutLineForLine) {
  Reconstruction r;
  Camera camera;
  camera.camera_id = 3;
  camera.model = CameraModelId::kSimpleRadial;
  camera.width = 640;
  camera.height = 480;
  camera.params = {500.25, 320, 240, -0.125};
  r.AddCamera(camera);
  Image image;
  image.image_id = 2;
  image.name = "a.jpg";
  image.camera_id = 3;
  image.pose.params = {0, 0, 0, 1, -2, 0.5};
  r.AddImage(image);
  Point3D point;
  point.xyz = {1.5, -2, 3};
  point.color = {10, 20, 30};
  point.error = 0.75;
  const Point3DId p = r.AddPoint(point);
  r.AddObservation(2, {100.5, 200.25}, kNoPoint3D);
  r.AddObservation(2, {12, 34}, p);
  Image unregistered = image;
  unregistered.image_id = 5;
  unregistered.name = "not-written.jpg";
  unregistered.registered = false;
  r.AddImage(unregistered);

  WriteColmapText(r, dir_.string());
  EXPECT_EQ(ReadText(dir_ / "cameras.txt"),
            "# Camera list with one line of data per camera:\n"
            "#   CAMERA_ID, MODEL, WIDTH, HEIGHT, PARAMS[]\n"
            "# Number of cameras: 1\n"
            "3 SIMPLE_RADIAL 640 480 500.25 320 240 -0.125\n");
  EXPECT_EQ(ReadText(dir_ / "images.txt"),
            "# Image list with two lines of data per image:\n"
            "#   IMAGE_ID, QW, QX, QY, QZ, TX, TY, TZ, CAMERA_ID, NAME\n"
            "#   POINTS2D[] as (X, Y, POINT3D_ID)\n"
            "# Number of images: 1, mean observations per image: 1\n"
            "2 1 0 0 0 1 -2 0.5 3 a.jpg\n"
            "100.5 200.25 -1 12 34 1\n");
  EXPECT_EQ(ReadText(dir_ / "points3D.txt"),
            "# 3D point list with one line of data per point:\n"
            "#   POINT3D_ID, X, Y, Z, R, G, B, ERROR, TRACK[] as "
            "(IMAGE_ID, POINT2D_IDX)\n"
            "# Number of points: 1, mean track length: 1\n"
            "1 1.5 -2 3 10 20 30 0.75 2 1\n");
}

TEST_F(ColmapModelTest, QuaternionsAreUnitWithNonNegativeW) {
  const Reconstruction r = MessyModel(CameraModelId::kPinhole);
  WriteColmapText(r, dir_.string());
  std::istringstream lines(ReadText(dir_ / "images.txt"));
  std::string line;
  for (int i = 0; i < 4; ++i) std::getline(lines, line);  // the header
  size_t num_images = 0;
  while (std::getline(lines, line)) {
    std::istringstream fields(line);
    ImageId id;
    double q[4];
    fields >> id >> q[0] >> q[1] >> q[2] >> q[3];
    ASSERT_TRUE(fields) << line;
    EXPECT_GE(q[0], 0) << line;
    EXPECT_NEAR(q[0] * q[0] + q[1] * q[1] + q[2] * q[2] + q[3] * q[3], 1,
                1e-15);
    if (num_images++ == 0) {
      // 4 rad about z is q = (cos 2, 0, 0, sin 2) with cos 2 < 0: flipped.
      EXPECT_NEAR(q[0], -std::cos(2.0), 1e-15);
      EXPECT_EQ(q[1], 0);
      EXPECT_EQ(q[2], 0);
      EXPECT_NEAR(q[3], -std::sin(2.0), 1e-15);
    }
    std::getline(lines, line);  // the POINTS2D line
  }
  EXPECT_EQ(num_images, r.images().size());
}

TEST_F(ColmapModelTest, RefusesBalCameras) {
  Reconstruction r;
  Camera camera;
  camera.model = CameraModelId::kBal;
  camera.params = {500, 0, 0};
  r.AddCamera(camera);
  try {
    WriteColmapText(r, dir_.string());
    FAIL() << "a BAL camera was written";
  } catch (const InputError& e) {
    EXPECT_NE(std::string(e.what()).find("BAL"), std::string::npos) << e.what();
  }
  EXPECT_FALSE(fs::exists(dir_ / "cameras.txt"));
}

// A model as COLMAP 3.8 writes it (ids not contiguous, SIMPLE_PINHOLE and
// RADIAL cameras, a 2D point with no 3D point, CRLF line ends on one line).
TEST_F(ColmapModelTest, ReadsHandWrittenColmapModel) {
  WriteText(dir_ / "cameras.txt",
            "# Camera list with one line of data per camera:\n"
            "#   CAMERA_ID, MODEL, WIDTH, HEIGHT, PARAMS[]\n"
            "# Number of cameras: 2\n"
            "7 SIMPLE_PINHOLE 3072 2048 2759.48 1520.69 1006.81\n"
            "2 RADIAL 100 80 90 50 40 0.01 -0.002\r\n");
  const double s = std::sqrt(0.5);
  std::ostringstream images;
  images.precision(17);
  images << "# Image list with two lines of data per image:\n"
         << "# Number of images: 2, mean observations per image: 1.5\n"
         << "12 " << s << " 0 " << s << " 0 1 2 3 7 0000.jpg\n"
         << "10.5 20.5 42 30 40 -1 50 60 9\n"
         << "4 1 0 0 0 0 0 0 2 my photo.png\n"
         << "1 2 42\n";
  WriteText(dir_ / "images.txt", images.str());
  WriteText(dir_ / "points3D.txt",
            "# 3D point list with one line of data per point:\n"
            "42 1 2 3 255 0 7 0.5 12 0 4 0\n"
            "9 -1 -2 -3 1 2 3 1.25 12 2\n");

  const Reconstruction r = ReadColmapText(dir_.string());
  ASSERT_EQ(r.cameras().size(), 2u);
  EXPECT_EQ(r.camera(7).model, CameraModelId::kPinhole);
  EXPECT_EQ(r.camera(7).params,
            (std::vector<double>{2759.48, 2759.48, 1520.69, 1006.81}));
  EXPECT_EQ(r.camera(7).width, 3072);
  EXPECT_EQ(r.camera(2).model, CameraModelId::kRadial);
  EXPECT_EQ(r.camera(2).params.size(), 5u);

  ASSERT_EQ(r.images().size(), 2u);
  const Image& a = r.image(12);
  EXPECT_EQ(a.name, "0000.jpg");
  EXPECT_EQ(a.camera_id, 7u);
  // 90 degrees about y.
  Eigen::Matrix3d expected;
  expected << 0, 0, 1, 0, 1, 0, -1, 0, 0;
  EXPECT_LT((a.pose.Rotation() - expected).norm(), 1e-12);
  EXPECT_EQ(a.pose.Translation(), Eigen::Vector3d(1, 2, 3));
  ASSERT_EQ(a.observations.size(), 3u);
  EXPECT_EQ(a.observations[0].xy, Eigen::Vector2d(10.5, 20.5));
  EXPECT_FALSE(a.observations[1].HasPoint3D());
  EXPECT_EQ(r.image(4).name, "my photo.png");

  // COLMAP's 42 and 9 become our 1 and 2, in file order.
  ASSERT_EQ(r.points().size(), 2u);
  const Point3D& p42 = r.point(1);
  EXPECT_EQ(p42.xyz, Eigen::Vector3d(1, 2, 3));
  EXPECT_EQ(p42.color, (std::array<uint8_t, 3>{{255, 0, 7}}));
  EXPECT_EQ(p42.error, 0.5);
  ASSERT_EQ(p42.track.size(), 2u);
  EXPECT_EQ(p42.track[1].image_id, 4u);
  EXPECT_EQ(a.observations[0].point3d_id, 1u);
  EXPECT_EQ(r.image(4).observations[0].point3d_id, 1u);
  EXPECT_EQ(a.observations[2].point3d_id, 2u);
  EXPECT_EQ(r.NumObservations(), 3u);
}

// The data lines of a model file, sorted (COLMAP writes in hash order),
// and its header comment lines in order.
std::pair<std::vector<std::string>, std::vector<std::string>> SplitModelFile(
    const fs::path& path) {
  std::istringstream in(ReadText(path));
  std::vector<std::string> header, data;
  for (std::string line; std::getline(in, line);) {
    (line.rfind("#", 0) == 0 ? header : data).push_back(line);
  }
  std::sort(data.begin(), data.end());
  return {header, data};
}

// COLMAP 3.8 itself reads our files and writes them back identically (up
// to its line order): the format is COLMAP's, to the byte.
TEST_F(ColmapModelTest, ColmapRewritesOurModelIdentically) {
  if (std::system("command -v colmap >/dev/null 2>&1") != 0) {
    GTEST_SKIP() << "colmap (Debian package colmap) is not installed";
  }
  const fs::path ours = dir_ / "ours", theirs = dir_ / "theirs";
  fs::create_directories(theirs);
  WriteColmapText(MessyModel(CameraModelId::kRadial), ours.string());
  const std::string command = "colmap model_converter --input_path " +
                              ours.string() + " --output_path " +
                              theirs.string() +
                              " --output_type TXT >/dev/null 2>&1";
  ASSERT_EQ(std::system(command.c_str()), 0) << command;
  for (const char* file : {"cameras.txt", "images.txt", "points3D.txt"}) {
    SCOPED_TRACE(file);
    const auto a = SplitModelFile(ours / file);
    const auto b = SplitModelFile(theirs / file);
    EXPECT_EQ(a.first, b.first);
    ASSERT_EQ(a.second.size(), b.second.size());
    EXPECT_GT(a.second.size(), 0u);
    for (size_t i = 0; i < a.second.size(); ++i) {
      EXPECT_EQ(a.second[i], b.second[i]);
    }
  }
  const Reconstruction read = ReadColmapText(theirs.string());
  EXPECT_EQ(read.NumObservations(),
            MessyModel(CameraModelId::kRadial).NumObservations());
}

}  // namespace
}  // namespace vantage
