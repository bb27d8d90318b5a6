// ReadColmapBinary: our binary files and COLMAP 3.8's read back as the same
// model the text files hold; a damaged file is one InputError naming it
// and the byte where it went wrong.
#include <gtest/gtest.h>

#include <cstdlib>
#include <cstring>
#include <string>

#include "datasets/synthetic_scene.h"
#include "io/models/colmap_binary_model.h"
#include "io/models/colmap_model.h"
#include "pipeline/base/error.h"
#include "tests/support/temp_dir_test.h"

namespace vantage {
namespace {

namespace fs = std::filesystem;

using ColmapBinaryReaderTest = TempDirTest;

Reconstruction Model() {
  SyntheticSceneOptions options;
  options.num_cameras = 5;
  options.num_points = 200;
  options.model = CameraModelId::kSimpleRadial;
  options.seed = 5;
  Reconstruction r = SynthesizeScene(options).truth;
  r.AddObservation(r.images().begin()->first, {12.5, 7.25}, kNoPoint3D);
  int i = 0;
  for (auto& [id, point] : r.mutable_points()) {
    point.color = {static_cast<uint8_t>(i), 9, static_cast<uint8_t>(2 * i)};
    point.error = 0.5 + 0.001 * i++;
  }
  return r;
}

// The same model, bit for bit: poses pass through the same quaternion
// conversion in both formats, and both keep every double exactly. Points
// are compared through the features that observe them, since the readers
// number points in file order and COLMAP writes them in an order of its
// own.
void ExpectSameModel(const Reconstruction& a, const Reconstruction& b,
                     double pose_tolerance = 0) {
  ASSERT_EQ(a.cameras().size(), b.cameras().size());
  for (const auto& [id, camera] : a.cameras()) {
    EXPECT_EQ(camera.model, b.camera(id).model);
    EXPECT_EQ(camera.width, b.camera(id).width);
    EXPECT_EQ(camera.params, b.camera(id).params);
  }
  ASSERT_EQ(a.images().size(), b.images().size());
  ASSERT_EQ(a.points().size(), b.points().size());
  for (const auto& [id, image] : a.images()) {
    const Image& other = b.image(id);
    EXPECT_EQ(image.name, other.name);
    EXPECT_EQ(image.camera_id, other.camera_id);
    for (int p = 0; p < 6; ++p) {
      EXPECT_NEAR(image.pose.params[p], other.pose.params[p], pose_tolerance)
          << image.name;
    }
    ASSERT_EQ(image.observations.size(), other.observations.size());
    for (size_t k = 0; k < image.observations.size(); ++k) {
      const Observation& obs = image.observations[k];
      EXPECT_EQ(obs.xy, other.observations[k].xy);
      ASSERT_EQ(obs.HasPoint3D(), other.observations[k].HasPoint3D());
      if (!obs.HasPoint3D()) continue;
      const Point3D& point = a.point(obs.point3d_id);
      const Point3D& seen = b.point(other.observations[k].point3d_id);
      EXPECT_EQ(point.xyz, seen.xyz);
      EXPECT_EQ(point.color, seen.color);
      EXPECT_EQ(point.error, seen.error);
      EXPECT_EQ(point.track.size(), seen.track.size());
    }
  }
}

TEST_F(ColmapBinaryReaderTest, ReadsOurBinaryModelAsTheTextModel) {
  const Reconstruction model = Model();
  WriteColmapBinary(model, (dir_ / "bin").string());
  WriteColmapText(model, (dir_ / "text").string());
  ExpectSameModel(ReadColmapBinary((dir_ / "bin").string()),
                  ReadColmapText((dir_ / "text").string()));
}

// COLMAP 3.8's own binary writer, from our text model.
TEST_F(ColmapBinaryReaderTest, ReadsColmapsBinaryModel) {
  if (std::system("command -v colmap >/dev/null 2>&1") != 0) {
    GTEST_SKIP() << "colmap (Debian package colmap) is not installed";
  }
  WriteColmapText(Model(), (dir_ / "text").string());
  fs::create_directories(dir_ / "theirs");
  const std::string command = "colmap model_converter --input_path " +
                              (dir_ / "text").string() + " --output_path " +
                              (dir_ / "theirs").string() +
                              " --output_type BIN >/dev/null 2>&1";
  ASSERT_EQ(std::system(command.c_str()), 0) << command;
  // COLMAP normalises the quaternions it reads again: the last bit of a
  // pose may differ.
  ExpectSameModel(ReadColmapBinary((dir_ / "theirs").string()),
                  ReadColmapText((dir_ / "text").string()), 1e-14);
}

std::string ErrorOf(const fs::path& dir) {
  try {
    ReadColmapBinary(dir.string());
  } catch (const InputError& e) {
    return e.what();
  }
  return "no error";
}

TEST_F(ColmapBinaryReaderTest, DamagedFilesAreOneLineErrors) {
  WriteColmapBinary(Model(), dir_.string());
  const fs::path images = dir_ / "images.bin";
  const std::string good = ReadText(images);

  // A cut in the last camera's last parameter. (A cut images.bin fails
  // earlier, at the first count that no longer fits, as the huge count
  // below does.)
  const fs::path cameras = dir_ / "cameras.bin";
  const std::string cameras_good = ReadText(cameras);
  WriteText(cameras, cameras_good.substr(0, cameras_good.size() - 3));
  EXPECT_EQ(ErrorOf(dir_), cameras.string() + ": byte " +
                               std::to_string(cameras_good.size() - 8) +
                               ": truncated file (reading camera parameter)");
  WriteText(cameras, cameras_good);

  WriteText(images, good + "x");
  EXPECT_NE(ErrorOf(dir_).find("1 bytes of trailing data"), std::string::npos);

  std::string huge = good;
  const uint64_t count = uint64_t{1} << 60;
  std::memcpy(huge.data(), &count, sizeof(count));
  WriteText(images, huge);
  EXPECT_NE(ErrorOf(dir_).find("image count 1152921504606846976 is more "
                               "than the file holds"),
            std::string::npos)
      << ErrorOf(dir_);
  WriteText(images, good);

  // Camera model id 4 (COLMAP's OPENCV), after the count and the id.
  std::string opencv = cameras_good;
  const int32_t model = 4;
  std::memcpy(opencv.data() + 12, &model, sizeof(model));
  WriteText(cameras, opencv);
  EXPECT_EQ(ErrorOf(dir_),
            cameras.string() +
                ": byte 12: unsupported camera model id 4 (supported: "
                "SIMPLE_PINHOLE 0, PINHOLE 1, SIMPLE_RADIAL 2, RADIAL 3)");

  fs::remove(cameras);
  EXPECT_EQ(ErrorOf(dir_), cameras.string() + ": cannot open");
}

}  // namespace
}  // namespace vantage
