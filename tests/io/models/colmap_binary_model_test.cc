// COLMAP's binary model as we write it: read back by a reader written here
// from COLMAP's format description (not from our writer), it holds the
// same model as our text files; and COLMAP 3.8, when installed, converts
// it to exactly our text files.
#include "io/models/colmap_binary_model.h"

#include <gtest/gtest.h>

#include <Eigen/Geometry>
#include <algorithm>
#include <cstdlib>
#include <cstring>
#include <fstream>
#include <sstream>

#include "datasets/synthetic_scene.h"
#include "io/models/colmap_model.h"
#include "pipeline/base/error.h"
#include "tests/support/temp_dir_test.h"

namespace vantage {
namespace {

namespace fs = std::filesystem;

class Bytes {
 public:
  explicit Bytes(const fs::path& path) : data_(ReadText(path)) {}
  template <typename T>
  T Get() {
    T value;
    EXPECT_LE(at_ + sizeof(T), data_.size()) << "truncated";
    std::memcpy(&value, data_.data() + std::min(at_, data_.size() - sizeof(T)),
                sizeof(T));
    at_ += sizeof(T);
    return value;
  }
  std::string String() {
    const size_t end = data_.find('\0', at_);
    std::string s = data_.substr(at_, end - at_);
    at_ = end + 1;
    return s;
  }
  bool AtEnd() const { return at_ == data_.size(); }

 private:
  std::string data_;
  size_t at_ = 0;
};

using ColmapBinaryModelTest = TempDirTest;

Reconstruction Model() {
  SyntheticSceneOptions options;
  options.num_cameras = 5;
  options.num_points = 200;
  options.model = CameraModelId::kRadial;
  options.seed = 3;
  Reconstruction r = SynthesizeScene(options).truth;
  r.AddObservation(r.images().begin()->first, {12.5, 7.25}, kNoPoint3D);
  int i = 0;
  for (auto& [id, point] : r.mutable_points()) {
    point.color = {static_cast<uint8_t>(i), 7, static_cast<uint8_t>(3 * i)};
    point.error = 0.25 + 0.001 * i++;
  }
  return r;
}

TEST_F(ColmapBinaryModelTest, BinaryModelHoldsWhatTheTextModelHolds) {
  const Reconstruction model = Model();
  WriteColmapBinary(model, dir_.string());
  const Reconstruction text = [&] {
    WriteColmapText(model, (dir_ / "text").string());
    return ReadColmapText((dir_ / "text").string());
  }();

  Bytes cameras(dir_ / "cameras.bin");
  ASSERT_EQ(cameras.Get<uint64_t>(), model.cameras().size());
  for (size_t k = 0; k < model.cameras().size(); ++k) {
    const Camera& c = model.camera(cameras.Get<uint32_t>());
    EXPECT_EQ(cameras.Get<int32_t>(), 3);  // COLMAP's RADIAL
    EXPECT_EQ(cameras.Get<uint64_t>(), static_cast<uint64_t>(c.width));
    EXPECT_EQ(cameras.Get<uint64_t>(), static_cast<uint64_t>(c.height));
    for (double p : c.params) EXPECT_EQ(cameras.Get<double>(), p);
  }
  EXPECT_TRUE(cameras.AtEnd());

  Bytes images(dir_ / "images.bin");
  ASSERT_EQ(images.Get<uint64_t>(), model.images().size());
  for (size_t k = 0; k < model.images().size(); ++k) {
    const ImageId id = images.Get<uint32_t>();
    const Image& ours = model.image(id);
    const Image& read = text.image(id);  // through COLMAP's text format
    double q[4], t[3];
    for (double& v : q) v = images.Get<double>();
    for (double& v : t) v = images.Get<double>();
    const Eigen::Matrix3d r =
        Eigen::Quaterniond(q[0], q[1], q[2], q[3]).toRotationMatrix();
    EXPECT_GE(q[0], 0);
    EXPECT_LT((r - read.pose.Rotation()).norm(), 1e-12);
    EXPECT_LT(
        (Eigen::Vector3d(t[0], t[1], t[2]) - read.pose.Translation()).norm(),
        1e-12);
    EXPECT_EQ(images.Get<uint32_t>(), ours.camera_id);
    EXPECT_EQ(images.String(), ours.name);
    ASSERT_EQ(images.Get<uint64_t>(), ours.observations.size());
    for (const Observation& obs : ours.observations) {
      EXPECT_EQ(images.Get<double>(), obs.xy.x());
      EXPECT_EQ(images.Get<double>(), obs.xy.y());
      const uint64_t point = images.Get<uint64_t>();
      EXPECT_EQ(point, obs.HasPoint3D() ? obs.point3d_id : ~uint64_t{0});
    }
  }
  EXPECT_TRUE(images.AtEnd());

  Bytes points(dir_ / "points3D.bin");
  ASSERT_EQ(points.Get<uint64_t>(), model.points().size());
  for (size_t k = 0; k < model.points().size(); ++k) {
    const Point3D& p = model.point(points.Get<uint64_t>());
    for (int i = 0; i < 3; ++i) EXPECT_EQ(points.Get<double>(), p.xyz[i]);
    for (int c = 0; c < 3; ++c) EXPECT_EQ(points.Get<uint8_t>(), p.color[c]);
    EXPECT_EQ(points.Get<double>(), p.error);
    ASSERT_EQ(points.Get<uint64_t>(), p.track.size());
    for (const TrackElement& el : p.track) {
      EXPECT_EQ(points.Get<uint32_t>(), el.image_id);
      EXPECT_EQ(points.Get<uint32_t>(), el.point2d_idx);
    }
  }
  EXPECT_TRUE(points.AtEnd());
}

std::vector<std::string> SortedDataLines(const fs::path& path) {
  std::istringstream in(ReadText(path));
  std::vector<std::string> lines;
  for (std::string line; std::getline(in, line);) {
    if (line.rfind("#", 0) != 0) lines.push_back(line);
  }
  std::sort(lines.begin(), lines.end());
  return lines;
}

// COLMAP 3.8 reads our binary files and writes, as text, exactly what our
// text writer writes (up to its line order).
TEST_F(ColmapBinaryModelTest, ColmapConvertsOurBinaryModelToOurTextModel) {
  if (std::system("command -v colmap >/dev/null 2>&1") != 0) {
    GTEST_SKIP() << "colmap (Debian package colmap) is not installed";
  }
  const Reconstruction model = Model();
  WriteColmapBinary(model, (dir_ / "bin").string());
  WriteColmapText(model, (dir_ / "ours").string());
  fs::create_directories(dir_ / "theirs");
  const std::string command = "colmap model_converter --input_path " +
                              (dir_ / "bin").string() + " --output_path " +
                              (dir_ / "theirs").string() +
                              " --output_type TXT >/dev/null 2>&1";
  ASSERT_EQ(std::system(command.c_str()), 0) << command;
  for (const char* file : {"cameras.txt", "images.txt", "points3D.txt"}) {
    SCOPED_TRACE(file);
    const auto ours = SortedDataLines(dir_ / "ours" / file);
    EXPECT_GT(ours.size(), 0u);
    EXPECT_EQ(ours, SortedDataLines(dir_ / "theirs" / file));
  }
}

TEST_F(ColmapBinaryModelTest, BinaryModelRefusesWhatColmapCannotStore) {
  Reconstruction model = Model();
  model.mutable_images().begin()->second.name = "";
  EXPECT_THROW(WriteColmapBinary(model, (dir_ / "m").string()), InputError);
  EXPECT_FALSE(fs::exists(dir_ / "m"));
}

}  // namespace
}  // namespace vantage
