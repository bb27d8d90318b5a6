#include "io/models/bal_io.h"

#include <bzlib.h>
#include <gtest/gtest.h>
#include <unistd.h>

#include <cmath>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <iterator>
#include <string>
#include <vector>

#include "pipeline/base/error.h"
#include "tests/support/temp_dir_test.h"

namespace vantage {
namespace {

namespace fs = std::filesystem;

std::string Bzip2(const std::string& text) {
  std::string out(text.size() + text.size() / 100 + 1024, '\0');
  unsigned int size = static_cast<unsigned int>(out.size());
  const int rc = BZ2_bzBuffToBuffCompress(
      out.data(), &size, const_cast<char*>(text.data()),
      static_cast<unsigned int>(text.size()), 9, 0, 0);
  EXPECT_EQ(rc, BZ_OK);
  out.resize(size);
  return out;
}

// A valid problem whose line numbers the malformed cases refer to:
// line 1 header, 2-5 observations, 6-14 camera 0, 15-23 camera 1,
// 24-32 points 0..2.
std::vector<std::string> GoodLines() {
  std::vector<std::string> lines = {"2 3 4", "0 0 -1.5 2.25", "1 0 3.125 -4",
                                    "0 1 5 6", "1 2 -7 8.5"};
  const char* camera[2][9] = {
      {"0.01", "0.02", "0.03", "0.1", "0.2", "0.3", "500", "-1e-7", "2e-13"},
      {"-0.01", "0.5", "0", "1", "2", "3", "450.5", "0", "0"}};
  for (const auto& block : camera) lines.insert(lines.end(), block, block + 9);
  for (int i = 0; i < 9; ++i) lines.push_back(std::to_string(i) + ".5");
  return lines;
}

std::string Join(const std::vector<std::string>& lines) {
  std::string text;
  for (const std::string& line : lines) text += line + "\n";
  return text;
}

// Exact equality, telling -0 from 0.
::testing::AssertionResult SameDouble(double a, double b) {
  if (std::memcmp(&a, &b, sizeof(double)) == 0) {
    return ::testing::AssertionSuccess();
  }
  return ::testing::AssertionFailure()
         << std::hexfloat << a << " != " << b << std::defaultfloat;
}

void ExpectSameReconstruction(const Reconstruction& a,
                              const Reconstruction& b) {
  ASSERT_EQ(a.cameras().size(), b.cameras().size());
  for (const auto& [id, camera] : a.cameras()) {
    const Camera& other = b.camera(id);
    EXPECT_EQ(other.model, camera.model);
    ASSERT_EQ(other.params.size(), camera.params.size());
    for (size_t k = 0; k < camera.params.size(); ++k) {
      EXPECT_TRUE(SameDouble(other.params[k], camera.params[k]));
    }
  }
  ASSERT_EQ(a.images().size(), b.images().size());
  for (const auto& [id, image] : a.images()) {
    const Image& other = b.image(id);
    EXPECT_EQ(other.camera_id, image.camera_id);
    EXPECT_EQ(other.name, image.name);
    for (int k = 0; k < 6; ++k) {
      EXPECT_TRUE(SameDouble(other.pose.params[k], image.pose.params[k]));
    }
    ASSERT_EQ(other.observations.size(), image.observations.size());
    for (size_t k = 0; k < image.observations.size(); ++k) {
      EXPECT_EQ(other.observations[k].point3d_id,
                image.observations[k].point3d_id);
      EXPECT_TRUE(SameDouble(other.observations[k].xy.x(),
                             image.observations[k].xy.x()));
      EXPECT_TRUE(SameDouble(other.observations[k].xy.y(),
                             image.observations[k].xy.y()));
    }
  }
  ASSERT_EQ(a.points().size(), b.points().size());
  for (const auto& [id, point] : a.points()) {
    const Point3D& other = b.point(id);
    for (int k = 0; k < 3; ++k) {
      EXPECT_TRUE(SameDouble(other.xyz[k], point.xyz[k]));
    }
    ASSERT_EQ(other.track.size(), point.track.size());
    for (size_t k = 0; k < point.track.size(); ++k) {
      EXPECT_EQ(other.track[k].image_id, point.track[k].image_id);
      EXPECT_EQ(other.track[k].point2d_idx, point.track[k].point2d_idx);
    }
  }
}

// Three BAL cameras, five points, values that a lossy format would change.
Reconstruction SmallScene() {
  const double kTricky[] = {
      1.0 / 3.0, -2.718281828459045,  1e-310, 6.02214076e23, -0.0,
      0.1 + 0.2, 123456789.123456789, -1e-5};
  Reconstruction scene;
  for (int i = 0; i < 3; ++i) {
    Camera camera;
    camera.camera_id = i + 1;
    camera.model = CameraModelId::kBal;
    camera.params = {500.0 + i / 7.0, -1e-7 * (i + 1), 3.3e-13};
    scene.AddCamera(camera);
    Image image;
    image.image_id = i + 1;
    image.camera_id = i + 1;
    image.name = "camera_" + std::to_string(i);
    for (int k = 0; k < 6; ++k) image.pose.params[k] = kTricky[(i + k) % 8];
    scene.AddImage(image);
  }
  for (int j = 0; j < 5; ++j) {
    Point3D point;
    point.xyz = Eigen::Vector3d(j / 3.0, -0.1 * j, 1e3 + j * M_PI);
    scene.AddPoint(point);
  }
  // Image by image, which is the order WriteBal writes and ReadBal adds.
  for (int i = 0; i < 3; ++i) {
    for (int j = 0; j < 5; ++j) {
      if ((i + j) % 3 == 0 && j != 0) continue;
      scene.AddObservation(
          i + 1, Eigen::Vector2d(10.5 * j - 1.0 / 3.0, -7.25 * i + 1e-9),
          j + 1);
    }
  }
  return scene;
}

class BalIoTest : public TempDirTest {
 protected:
  std::string Path(const std::string& name) const {
    return (dir_ / name).string();
  }

  // Writes `text` to a file and returns ReadBal's error message for it.
  std::string ErrorFor(const std::string& text,
                       const std::string& name = "bad.txt") {
    const std::string path = Path(name);
    WriteText(path, text);
    return ErrorForFile(path);
  }

  static std::string ErrorForFile(const std::string& path) {
    try {
      ReadBal(path);
    } catch (const InputError& e) {
      return e.what();
    }
    ADD_FAILURE() << "ReadBal(" << path << ") did not throw";
    return "";
  }

  // Checks "PATH:LINE: " at the start, one line, and every word in it.
  void ExpectError(const std::string& message, int line,
                   const std::vector<std::string>& words,
                   const std::string& name = "bad.txt") {
    const std::string prefix = Path(name) + ":" + std::to_string(line) + ": ";
    EXPECT_EQ(message.rfind(prefix, 0), 0u)
        << "expected prefix '" << prefix << "' in: " << message;
    EXPECT_EQ(message.find('\n'), std::string::npos) << message;
    for (const std::string& word : words) {
      EXPECT_NE(message.find(word), std::string::npos)
          << "'" << word << "' missing from: " << message;
    }
  }
};

TEST_F(BalIoTest, ReadsTheDocumentedMapping) {
  const std::string path = Path("good.txt");
  WriteText(path, Join(GoodLines()));
  const Reconstruction r = ReadBal(path);

  ASSERT_EQ(r.cameras().size(), 2u);
  ASSERT_EQ(r.images().size(), 2u);
  ASSERT_EQ(r.points().size(), 3u);
  EXPECT_EQ(r.NumObservations(), 4u);

  const Camera& camera = r.camera(1);
  EXPECT_EQ(camera.model, CameraModelId::kBal);
  EXPECT_EQ(camera.params, (std::vector<double>{500, -1e-7, 2e-13}));
  const Image& image = r.image(2);
  EXPECT_EQ(image.camera_id, 2u);
  EXPECT_EQ(image.name, "camera_1");
  EXPECT_EQ(image.pose.params, (std::array<double, 6>{-0.01, 0.5, 0, 1, 2, 3}));
  EXPECT_EQ(r.point(3).xyz, Eigen::Vector3d(6.5, 7.5, 8.5));

  // Observations in file order: image 1 sees points 1 and 2.
  const Image& first = r.image(1);
  ASSERT_EQ(first.observations.size(), 2u);
  EXPECT_EQ(first.observations[0].point3d_id, 1u);
  EXPECT_EQ(first.observations[0].xy, Eigen::Vector2d(-1.5, 2.25));
  EXPECT_EQ(first.observations[1].point3d_id, 2u);
  ASSERT_EQ(r.point(1).track.size(), 2u);
  EXPECT_EQ(r.point(1).track[1].image_id, 2u);
  EXPECT_EQ(r.point(1).track[1].point2d_idx, 0u);
}

TEST_F(BalIoTest, PlainRoundTripIsExact) {
  const Reconstruction scene = SmallScene();
  const std::string path = Path("scene.txt");
  WriteBal(scene, path);
  EXPECT_FALSE(fs::exists(path + ".tmp"));
  ExpectSameReconstruction(scene, ReadBal(path));
}

TEST_F(BalIoTest, Bzip2RoundTripIsExact) {
  const Reconstruction scene = SmallScene();
  const std::string path = Path("scene.txt.bz2");
  WriteBal(scene, path);
  EXPECT_EQ(ReadText(path).substr(0, 3), "BZh");
  EXPECT_FALSE(fs::exists(path + ".tmp"));
  ExpectSameReconstruction(scene, ReadBal(path));
}

TEST_F(BalIoTest, DetectsBzip2ByMagicNotBySuffix) {
  const std::string text = Join(GoodLines());
  WriteText(Path("compressed.txt"), Bzip2(text));
  WriteText(Path("plain.bz2"), text);
  EXPECT_EQ(ReadBal(Path("compressed.txt")).NumObservations(), 4u);
  EXPECT_EQ(ReadBal(Path("plain.bz2")).NumObservations(), 4u);
}

TEST_F(BalIoTest, ReadsConcatenatedBzip2Streams) {
  // Split inside a number, so the token also spans the two streams.
  const std::string text = Join(GoodLines());
  const size_t split = text.find("3.125") + 2;
  WriteText(Path("two.bz2"),
            Bzip2(text.substr(0, split)) + Bzip2(text.substr(split)));
  const Reconstruction r = ReadBal(Path("two.bz2"));
  EXPECT_EQ(r.image(2).observations[0].xy.x(), 3.125);
  EXPECT_EQ(r.points().size(), 3u);
}

TEST_F(BalIoTest, AcceptsCrlfBlankLinesAndCamerasOnOneLine) {
  std::vector<std::string> lines = GoodLines();
  std::string text;
  for (size_t i = 0; i < lines.size(); ++i) {
    // Camera 0's nine numbers on one line, as some writers do.
    const bool same_line = i >= 5 && i < 13;
    text += lines[i] + (same_line ? " " : "\r\n");
    if (i == 0) text += "\r\n";
  }
  const std::string path = Path("crlf.txt");
  WriteText(path, text);
  const Reconstruction r = ReadBal(path);
  EXPECT_EQ(r.camera(1).params, (std::vector<double>{500, -1e-7, 2e-13}));
  EXPECT_EQ(r.point(3).xyz, Eigen::Vector3d(6.5, 7.5, 8.5));
}

TEST_F(BalIoTest, AcceptsARepeatedObservation) {
  std::vector<std::string> lines = GoodLines();
  lines[0] = "2 3 5";
  lines.insert(lines.begin() + 2, "0 0 -1.5 2.25");
  WriteText(Path("repeat.txt"), Join(lines));
  const Reconstruction r = ReadBal(Path("repeat.txt"));
  EXPECT_EQ(r.image(1).observations.size(), 3u);
  EXPECT_EQ(r.point(1).track.size(), 3u);
}

TEST_F(BalIoTest, WriteNumbersImagesAndPointsInIdOrder) {
  Reconstruction scene;
  for (ImageId id : {9u, 5u}) {
    Camera camera;
    camera.camera_id = id * 10;
    camera.model = CameraModelId::kBal;
    camera.params = {100.0 + id, 0, 0};
    scene.AddCamera(camera);
    Image image;
    image.image_id = id;
    image.camera_id = id * 10;
    scene.AddImage(image);
  }
  for (double z : {1.0, 2.0}) {
    Point3D point;
    point.xyz = Eigen::Vector3d(0, 0, z);
    scene.AddPoint(point);  // ids 1, 2
  }
  scene.mutable_points().emplace(20, scene.point(2));  // renumber 2 as 20
  scene.mutable_points().erase(2);
  scene.AddObservation(9, Eigen::Vector2d(1, 2), 20);
  scene.AddObservation(5, Eigen::Vector2d(3, 4), 1);

  const std::string path = Path("renumbered.txt");
  WriteBal(scene, path);
  const Reconstruction r = ReadBal(path);
  // Image 5 comes first, so it is BAL camera 0 and image 1 on reading.
  EXPECT_EQ(r.camera(1).params[0], 105.0);
  EXPECT_EQ(r.camera(2).params[0], 109.0);
  EXPECT_EQ(r.point(2).xyz.z(), 2.0);
  ASSERT_EQ(r.image(1).observations.size(), 1u);
  EXPECT_EQ(r.image(1).observations[0].point3d_id, 1u);
  EXPECT_EQ(r.image(1).observations[0].xy, Eigen::Vector2d(3, 4));
  EXPECT_EQ(r.image(2).observations[0].point3d_id, 2u);
}

TEST_F(BalIoTest, WriteRejectsANonBalCamera) {
  Reconstruction scene = SmallScene();
  scene.mutable_cameras().at(2).model = CameraModelId::kPinhole;
  scene.mutable_cameras().at(2).params = {1, 1, 0, 0};
  const std::string path = Path("pinhole.txt");
  try {
    WriteBal(scene, path);
    FAIL() << "no exception";
  } catch (const InputError& e) {
    const std::string message = e.what();
    EXPECT_NE(message.find(path), std::string::npos) << message;
    EXPECT_NE(message.find("PINHOLE"), std::string::npos) << message;
  }
  EXPECT_FALSE(fs::exists(path));
  EXPECT_FALSE(fs::exists(path + ".tmp"));
}

TEST_F(BalIoTest, WriteRejectsACameraSharedByTwoImages) {
  Reconstruction scene = SmallScene();
  scene.mutable_images().at(3).camera_id = 1;
  const std::string path = Path("shared.txt");
  try {
    WriteBal(scene, path);
    FAIL() << "no exception";
  } catch (const InputError& e) {
    EXPECT_NE(std::string(e.what()).find("shared by images 1 and 3"),
              std::string::npos)
        << e.what();
  }
  EXPECT_FALSE(fs::exists(path));
}

TEST_F(BalIoTest, WriteRejectsNonFiniteValues) {
  Reconstruction scene = SmallScene();
  scene.mutable_points().at(4).xyz.y() = std::nan("");
  const std::string path = Path("nan.txt.bz2");
  try {
    WriteBal(scene, path);
    FAIL() << "no exception";
  } catch (const InputError& e) {
    EXPECT_NE(std::string(e.what()).find("non-finite"), std::string::npos)
        << e.what();
  }
  EXPECT_FALSE(fs::exists(path));
  EXPECT_FALSE(fs::exists(path + ".tmp"));
}

TEST_F(BalIoTest, WriteIntoAMissingFolderFailsCleanly) {
  const std::string path = Path("no/such/folder/scene.txt");
  // The system's refusal (no such folder), not the data's: exit code 4.
  EXPECT_THROW(WriteBal(SmallScene(), path), IoError);
  EXPECT_FALSE(fs::exists(path + ".tmp"));
}

TEST_F(BalIoTest, WriteReplacesAnExistingFile) {
  const std::string path = Path("scene.txt");
  WriteText(path, "old content");
  WriteBal(SmallScene(), path);
  EXPECT_EQ(ReadBal(path).points().size(), 5u);
}

// --- Malformed input: one case per test ---------------------------------

TEST_F(BalIoTest, EmptyFile) { ExpectError(ErrorFor(""), 1, {"empty file"}); }

TEST_F(BalIoTest, MissingFile) {
  const std::string path = Path("missing.txt");
  const std::string message = ErrorForFile(path);
  EXPECT_EQ(message, path + ": cannot open: No such file or directory");
}

TEST_F(BalIoTest, DirectoryInsteadOfFile) {
  const std::string message = ErrorForFile(dir_.string());
  EXPECT_EQ(message, dir_.string() + ": cannot open: Is a directory");
}

TEST_F(BalIoTest, TruncatedInObservations) {
  std::vector<std::string> lines = GoodLines();
  lines.resize(3);
  ExpectError(ErrorFor(Join(lines)), 3,
              {"unexpected end of file", "expected 4 observations, read 2"});
}

TEST_F(BalIoTest, TruncatedInsideAnObservationLine) {
  std::vector<std::string> lines = GoodLines();
  lines.resize(3);
  lines[2] = "1 0 3.125";
  ExpectError(ErrorFor(Join(lines)), 3,
              {"unexpected end of file", "expected 4 observations, read 1"});
}

TEST_F(BalIoTest, TruncatedInCameras) {
  std::vector<std::string> lines = GoodLines();
  lines.resize(19);
  ExpectError(ErrorFor(Join(lines)), 19,
              {"unexpected end of file", "18 camera parameters", "read 14"});
}

TEST_F(BalIoTest, TruncatedInPoints) {
  std::vector<std::string> lines = GoodLines();
  lines.resize(30);
  ExpectError(ErrorFor(Join(lines)), 30,
              {"unexpected end of file", "expected 3 points", "read 7"});
}

TEST_F(BalIoTest, ShortObservationLine) {
  std::vector<std::string> lines = GoodLines();
  lines[2] = "1 0 3.125";
  ExpectError(ErrorFor(Join(lines)), 3,
              {"observation 2 of 4", "has 3 numbers, expected 4"});
}

TEST_F(BalIoTest, ExtraNumberOnAnObservationLine) {
  std::vector<std::string> lines = GoodLines();
  lines[2] = "1 0 3.125 -4 9";
  ExpectError(ErrorFor(Join(lines)), 3, {"extra number '9'", "observation"});
}

TEST_F(BalIoTest, NonNumericCameraParameter) {
  std::vector<std::string> lines = GoodLines();
  lines[7] = "abc";
  ExpectError(ErrorFor(Join(lines)), 8, {"expected a number", "'abc'"});
}

TEST_F(BalIoTest, NonNumericPixel) {
  std::vector<std::string> lines = GoodLines();
  lines[3] = "0 1 5 6x";
  ExpectError(ErrorFor(Join(lines)), 4, {"expected a number", "'6x'"});
}

TEST_F(BalIoTest, FractionalCameraIndex) {
  std::vector<std::string> lines = GoodLines();
  lines[1] = "0.5 0 -1.5 2.25";
  ExpectError(ErrorFor(Join(lines)), 2,
              {"expected an integer camera index", "'0.5'"});
}

TEST_F(BalIoTest, CameraIndexOutOfRange) {
  std::vector<std::string> lines = GoodLines();
  lines[4] = "2 2 -7 8.5";
  ExpectError(ErrorFor(Join(lines)), 5,
              {"camera index 2 out of range", "declares 2 cameras"});
}

TEST_F(BalIoTest, NegativeCameraIndex) {
  std::vector<std::string> lines = GoodLines();
  lines[4] = "-1 2 -7 8.5";
  ExpectError(ErrorFor(Join(lines)), 5, {"camera index -1 out of range"});
}

TEST_F(BalIoTest, PointIndexOutOfRange) {
  std::vector<std::string> lines = GoodLines();
  lines[3] = "0 3 5 6";
  ExpectError(ErrorFor(Join(lines)), 4,
              {"point index 3 out of range", "declares 3 points"});
}

TEST_F(BalIoTest, NanCoordinate) {
  std::vector<std::string> lines = GoodLines();
  lines[25] = "nan";
  ExpectError(ErrorFor(Join(lines)), 26, {"non-finite value", "'nan'"});
}

TEST_F(BalIoTest, InfiniteCameraParameter) {
  std::vector<std::string> lines = GoodLines();
  lines[11] = "inf";
  ExpectError(ErrorFor(Join(lines)), 12, {"non-finite value", "'inf'"});
}

TEST_F(BalIoTest, InfinitePixel) {
  std::vector<std::string> lines = GoodLines();
  lines[1] = "0 0 -inf 2.25";
  ExpectError(ErrorFor(Join(lines)), 2, {"non-finite value", "'-inf'"});
}

TEST_F(BalIoTest, NumberBeyondDoubleRange) {
  std::vector<std::string> lines = GoodLines();
  lines[30] = "1e400";
  ExpectError(ErrorFor(Join(lines)), 31, {"out of double range", "'1e400'"});
}

TEST_F(BalIoTest, ExtraDataAfterTheLastPoint) {
  std::vector<std::string> lines = GoodLines();
  lines.push_back("7.5");
  ExpectError(ErrorFor(Join(lines)), 33,
              {"extra data after the last point", "'7.5'"});
}

TEST_F(BalIoTest, HeaderPromisesMoreObservationsThanTheBodyHas) {
  std::vector<std::string> lines = GoodLines();
  lines[0] = "2 3 5";
  // The fifth "observation" is camera 0's first parameter, alone on line 6.
  ExpectError(ErrorFor(Join(lines)), 6,
              {"observation 5 of 5", "has 1 number, expected 4"});
}

TEST_F(BalIoTest, HeaderPromisesFewerObservationsThanTheBodyHas) {
  std::vector<std::string> lines = GoodLines();
  lines[0] = "2 3 3";
  // The fourth observation shifts everything by four numbers.
  ExpectError(ErrorFor(Join(lines)), 29, {"extra data after the last point"});
}

TEST_F(BalIoTest, HeaderPromisesMorePointsThanTheBodyHas) {
  std::vector<std::string> lines = GoodLines();
  lines[0] = "2 4 4";
  ExpectError(ErrorFor(Join(lines)), 32,
              {"unexpected end of file", "expected 4 points", "read 9"});
}

TEST_F(BalIoTest, NegativeCountInHeader) {
  std::vector<std::string> lines = GoodLines();
  lines[0] = "2 -3 4";
  ExpectError(ErrorFor(Join(lines)), 1, {"negative number of points -3"});
}

TEST_F(BalIoTest, AbsurdCountInHeader) {
  std::vector<std::string> lines = GoodLines();
  lines[0] = "2 3 99999999999";
  ExpectError(ErrorFor(Join(lines)), 1,
              {"absurd number of observations 99999999999"});
}

TEST_F(BalIoTest, ShortHeader) {
  std::vector<std::string> lines = GoodLines();
  lines[0] = "2 3";
  ExpectError(ErrorFor(Join(lines)), 1, {"header line", "has 2 numbers"});
}

TEST_F(BalIoTest, ErrorLinesAreCountedInsideBzip2) {
  std::vector<std::string> lines = GoodLines();
  lines[7] = "abc";
  const std::string name = "bad.txt.bz2";
  ExpectError(ErrorFor(Bzip2(Join(lines)), name), 8, {"'abc'"}, name);
}

TEST_F(BalIoTest, CorruptBzip2Data) {
  // Long enough that the flipped bytes land in the compressed blocks.
  const Reconstruction scene = SmallScene();
  WriteBal(scene, Path("good.txt"));
  std::string compressed = Bzip2(ReadText(Path("good.txt")));
  for (size_t i = compressed.size() / 2; i < compressed.size() / 2 + 8; ++i) {
    compressed[i] = static_cast<char>(~compressed[i]);
  }
  const std::string path = Path("corrupt.bz2");
  WriteText(path, compressed);
  const std::string message = ErrorForFile(path);
  EXPECT_EQ(message.rfind(path + ": corrupt bzip2 data", 0), 0u) << message;
}

TEST_F(BalIoTest, TruncatedBzip2Data) {
  const std::string compressed = Bzip2(Join(GoodLines()));
  const std::string path = Path("cut.bz2");
  WriteText(path, compressed.substr(0, compressed.size() / 2));
  const std::string message = ErrorForFile(path);
  EXPECT_EQ(message.rfind(path + ": corrupt bzip2 data", 0), 0u) << message;
}

// --- Real data ------------------------------------------------------------

TEST_F(BalIoTest, ReadsLadybug49) {
  const std::string path =
      VANTAGE_SHARED_DATASETS "/bal/problem-49-7776-pre.txt.bz2";
  if (!fs::exists(path)) GTEST_SKIP() << "dataset not found: " << path;
  const Reconstruction r = ReadBal(path);
  EXPECT_EQ(r.images().size(), 49u);
  EXPECT_EQ(r.cameras().size(), 49u);
  EXPECT_EQ(r.points().size(), 7776u);
  EXPECT_EQ(r.NumObservations(), 31843u);
  // The first line of the body: "0 0     -3.326500e+02 2.620900e+02".
  EXPECT_EQ(r.image(1).observations.front().xy,
            Eigen::Vector2d(-3.326500e+02, 2.620900e+02));

  // And the writer reproduces every double of a real problem.
  WriteBal(r, Path("ladybug.txt"));
  ExpectSameReconstruction(r, ReadBal(Path("ladybug.txt")));
}

TEST_F(BalIoTest, ReadsDubrovnik16) {
  const std::string path =
      VANTAGE_SHARED_DATASETS "/bal/problem-16-22106-pre.txt.bz2";
  if (!fs::exists(path)) GTEST_SKIP() << "dataset not found: " << path;
  const Reconstruction r = ReadBal(path);
  EXPECT_EQ(r.images().size(), 16u);
  EXPECT_EQ(r.points().size(), 22106u);
  EXPECT_EQ(r.NumObservations(), 83718u);
}

}  // namespace
}  // namespace vantage
