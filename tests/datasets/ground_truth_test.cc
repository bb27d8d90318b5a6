#include "datasets/ground_truth.h"

#include <gtest/gtest.h>
#include <unistd.h>

#include <Eigen/Dense>
#include <filesystem>
#include <fstream>
#include <string>
#include <vector>

#include "pipeline/base/error.h"
#include "tests/support/temp_dir_test.h"

namespace vantage {
namespace {

namespace fs = std::filesystem;

const std::string kStrecha = std::string(VANTAGE_SHARED_DATASETS) + "/strecha";

class GroundTruthTest : public TempDirTest {
 protected:
  std::string Write(const std::string& name, const std::string& text) {
    const fs::path path = dir_ / name;
    fs::create_directories(path.parent_path());
    std::ofstream(path) << text;
    return path.string();
  }

  // The InputError message of `read`, checked to start with `path` (and
  // `line`, if positive), to be one line, and to hold `words`.
  template <typename Read>
  void ExpectError(Read read, const std::string& path, int line,
                   const std::vector<std::string>& words) {
    try {
      read();
      ADD_FAILURE() << "no error for " << path;
    } catch (const InputError& e) {
      const std::string message = e.what();
      const std::string where =
          path + (line > 0 ? ":" + std::to_string(line) + ": " : ":");
      EXPECT_EQ(message.rfind(where, 0), 0u) << message;
      EXPECT_EQ(message.find('\n'), std::string::npos) << message;
      for (const std::string& word : words) {
        EXPECT_NE(message.find(word), std::string::npos)
            << "'" << word << "' missing from: " << message;
      }
    }
  }
};

// The point nearest (least squares) to every camera's optical axis.
Eigen::Vector3d NearestToAxes(const GroundTruth& truth) {
  Eigen::Matrix3d A = Eigen::Matrix3d::Zero();
  Eigen::Vector3d b = Eigen::Vector3d::Zero();
  for (const auto& [name, camera] : truth) {
    const Eigen::Vector3d axis = camera.pose.world_to_camera.row(2).transpose();
    const Eigen::Matrix3d P =
        Eigen::Matrix3d::Identity() - axis * axis.transpose();
    A += P;
    b += P * camera.pose.center;
  }
  return A.ldlt().solve(b);
}

TEST_F(GroundTruthTest, ReadsRealFountainGroundTruth) {
  const std::string set = kStrecha + "/fountain-P11";
  if (!fs::exists(set + "/gt")) {
    GTEST_SKIP() << set << " not found (the shared datasets are absent)";
  }
  const GroundTruth truth = ReadStrechaGroundTruth(set + "/gt");
  ASSERT_EQ(truth.size(), 11u);
  EXPECT_EQ(truth.begin()->first, "0000.jpg");
  EXPECT_EQ(truth.rbegin()->first, "0010.jpg");
  const Eigen::Matrix3d K = ReadKMatrix(set + "/K.txt");
  EXPECT_NEAR(K(0, 0), 2759.48, 1e-9);
  EXPECT_NEAR(K(1, 2), 1006.81, 1e-9);
  for (const auto& [name, camera] : truth) {
    SCOPED_TRACE(name);
    EXPECT_EQ(camera.K, K);  // one shared camera
    EXPECT_EQ(camera.width, 3072);
    EXPECT_EQ(camera.height, 2048);
    EXPECT_EQ(camera.distortion, Eigen::Vector3d::Zero());
    const Eigen::Matrix3d& R = camera.pose.world_to_camera;
    EXPECT_LT((R * R.transpose() - Eigen::Matrix3d::Identity()).norm(), 1e-5);
    EXPECT_NEAR(R.determinant(), 1.0, 1e-5);
  }
  // The first file, as stored: R (camera to world) and C.
  const GroundTruthCamera& first = truth.at("0000.jpg");
  EXPECT_EQ(first.pose.world_to_camera(2, 0), -0.887537);  // R(0, 2)
  EXPECT_EQ(first.pose.center, Eigen::Vector3d(-7.28137, -7.57667, 0.204446));

  // Read with the right convention, every camera looks at the fountain:
  // the point nearest to all optical axes lies a few metres in front of
  // each camera, near its axis, inside its image. With rows and columns of
  // R mixed up, the axes are nearly parallel and meet nowhere.
  const Eigen::Vector3d target = NearestToAxes(truth);
  for (const auto& [name, camera] : truth) {
    const Eigen::Vector3d x =
        camera.pose.world_to_camera * (target - camera.pose.center);
    EXPECT_GT(x.z(), 2.0) << name;
    EXPECT_LT(x.z(), 30.0) << name;
    // ... close to its optical axis: the axes really converge there.
    EXPECT_LT(x.head<2>().norm(), 0.1 * x.z()) << name;
    const Eigen::Vector3d pixel = camera.K * x / x.z();
    EXPECT_GT(pixel.x(), 0) << name;
    EXPECT_LT(pixel.x(), camera.width) << name;
    EXPECT_GT(pixel.y(), 0) << name;
    EXPECT_LT(pixel.y(), camera.height) << name;
  }
  // The set's folder reads the same as its gt/ folder.
  EXPECT_EQ(ReadGroundTruth(set).size(), 11u);
}

TEST_F(GroundTruthTest, ReadsRealHerzJesusGroundTruth) {
  const std::string gt = kStrecha + "/Herz-Jesus-P8/gt";
  if (!fs::exists(gt)) GTEST_SKIP() << gt << " not found";
  const GroundTruth truth = ReadGroundTruth(gt);
  EXPECT_EQ(truth.size(), 8u);
  EXPECT_EQ(GroundTruthPoses(truth).size(), 8u);
}

TEST_F(GroundTruthTest, StrechaFileGivesRTransposedAndCentre) {
  // 90 degrees about z, camera to world.
  const std::string path = Write("gt/a.png.camera",
                                 "100 0 50\n0 110 40\n0 0 1\n"
                                 "0 0 0\n"
                                 "0 -1 0\n1 0 0\n0 0 1\n"
                                 "1 2 3\n"
                                 "101 81\n");
  const GroundTruthCamera camera = ReadStrechaCamera(path);
  Eigen::Matrix3d expected;
  expected << 0, 1, 0, -1, 0, 0, 0, 0, 1;
  EXPECT_EQ(camera.pose.world_to_camera, expected);
  EXPECT_EQ(camera.pose.center, Eigen::Vector3d(1, 2, 3));
  EXPECT_EQ(camera.K(1, 1), 110);
  EXPECT_EQ(camera.width, 101);
  EXPECT_EQ(camera.height, 81);
  const GroundTruth truth = ReadGroundTruth((dir_ / "gt").string());
  ASSERT_EQ(truth.size(), 1u);
  EXPECT_EQ(truth.begin()->first, "a.png");

  // Written back, the file reads the same, digits unchanged.
  const std::string copy = (dir_ / "copy.camera").string();
  WriteStrechaCamera(camera, copy);
  EXPECT_EQ(ReadStrechaCamera(copy).pose.world_to_camera, expected);
  std::ifstream in(copy);
  std::string text((std::istreambuf_iterator<char>(in)), {});
  EXPECT_EQ(text,
            "100 0 50\n0 110 40\n0 0 1\n0 0 0\n0 -1 0\n1 0 0\n0 0 1\n"
            "1 2 3\n101 81\n");
}

TEST_F(GroundTruthTest, MiddleburyGivesRAndCentreFromT) {
  const std::string path = Write("temple_par.txt",
                                 "2\n"
                                 "t1.png 1520.4 0 302.32 0 1525.9 246.87 0 0 1 "
                                 "1 0 0 0 1 0 0 0 1 0.5 -1 2\n"
                                 "t2.png 1520.4 0 302.32 0 1525.9 246.87 0 0 1 "
                                 "0 0 1 0 1 0 -1 0 0 0 0 1\n");
  const GroundTruth truth = ReadGroundTruth(path);
  ASSERT_EQ(truth.size(), 2u);
  EXPECT_EQ(truth.at("t1.png").pose.center, Eigen::Vector3d(-0.5, 1, -2));
  const GroundTruthPose& pose = truth.at("t2.png").pose;
  // x = K (R X + t) and x = K R (X - C) agree for any X.
  const Eigen::Vector3d X(0.3, -0.7, 2.5), t(0, 0, 1);
  EXPECT_LT((pose.world_to_camera * (X - pose.center) -
             (pose.world_to_camera * X + t))
                .norm(),
            1e-15);
  EXPECT_EQ(truth.at("t2.png").K(0, 2), 302.32);
  EXPECT_EQ(truth.at("t2.png").width, 0);  // not in the format
}

TEST_F(GroundTruthTest, MalformedFilesNameFileLineAndProblem) {
  const std::string rows = "1 0 0\n0 1 0\n0 0 1\n";
  std::string p =
      Write("short.camera", rows + "0 0 0\n" + rows + "1 2 3\n640\n");
  ExpectError([&] { ReadStrechaCamera(p); }, p, 9,
              {"missing image height", "file ends early"});
  p = Write("word.camera", rows + "0 x 0\n" + rows + "1 2 3\n640 480\n");
  ExpectError([&] { ReadStrechaCamera(p); }, p, 4, {"bad distortion d 'x'"});
  p = Write("extra.camera", rows + "0 0 0\n" + rows + "1 2 3\n640 480 7\n");
  ExpectError([&] { ReadStrechaCamera(p); }, p, 9, {"unexpected data"});
  p = Write("rot.camera",
            rows + "0 0 0\n1 0 0\n0 1 0\n0 1 1\n1 2 3\n640 480\n");
  ExpectError([&] { ReadStrechaCamera(p); }, p, 7, {"R is not a rotation"});
  p = Write("mirror.camera",
            rows + "0 0 0\n-1 0 0\n0 1 0\n0 0 1\n1 2 3\n640 480\n");
  ExpectError([&] { ReadStrechaCamera(p); }, p, 7, {"R is not a rotation"});
  p = Write("k.camera", "1 0 0\n0 1 0\n0 0 0\n0 0 0\n" + rows + "1 2 3\n1 1\n");
  ExpectError([&] { ReadStrechaCamera(p); }, p, 3, {"not an intrinsic matrix"});
  p = Write("size.camera", rows + "0 0 0\n" + rows + "1 2 3\n640 -480\n");
  ExpectError([&] { ReadStrechaCamera(p); }, p, 9, {"bad image height '-480'"});

  const std::string record = "a.png " + rows + rows + "0 0 0\n";
  const std::string other_record = "b.png " + rows + rows + "0 0 0\n";
  p = Write("few_par.txt", "3\n" + record + other_record);
  ExpectError([&] { ReadMiddleburyPar(p); }, p, 0,
              {"missing image name of camera 3 of 3"});
  p = Write("many_par.txt", "1\n" + record + "b.png 1\n");
  ExpectError([&] { ReadMiddleburyPar(p); }, p, 8, {"unexpected data"});
  p = Write("twice_par.txt", "2\n" + record + record);
  ExpectError([&] { ReadMiddleburyPar(p); }, p, 0, {"a.png is listed twice"});
  p = Write("count_par.txt", "two\n" + record);
  ExpectError([&] { ReadMiddleburyPar(p); }, p, 1, {"bad camera count"});

  p = Write("K.txt", "1 0 0 0 1 0 0 0\n");
  ExpectError([&] { ReadKMatrix(p); }, p, 1, {"missing K entry (3,3)"});

  const std::string none = (dir_ / "none").string();
  ExpectError([&] { ReadGroundTruth(none); }, none, 0, {"no such file"});
  const std::string other = Write("poses.txt", "1 2 3\n");
  ExpectError([&] { ReadGroundTruth(other); }, other, 0,
              {"unknown ground truth"});
  fs::create_directories(dir_ / "empty");
  const std::string empty = (dir_ / "empty").string();
  ExpectError([&] { ReadGroundTruth(empty); }, empty, 0, {"no NAME.camera"});
}

TEST(ScaleIntrinsicsTest, KeepsPixelEdgesInPlace) {
  Eigen::Matrix3d K;
  K << 2759.48, 0, 1520.69, 0, 2764.16, 1006.81, 0, 0, 1;
  const double sx = 1024.0 / 3072, sy = 683.0 / 2048;
  const Eigen::Matrix3d scaled = ScaleIntrinsics(K, sx, sy);
  // A ray hitting pixel (u, v) of the full image hits (u', v') with
  // u' + 0.5 = (u + 0.5) sx: the image edge -0.5 stays at -0.5.
  for (const Eigen::Vector3d& ray :
       {Eigen::Vector3d(0, 0, 1), Eigen::Vector3d(0.3, -0.2, 1)}) {
    const Eigen::Vector3d full = K * ray, small = scaled * ray;
    EXPECT_NEAR(small.x() + 0.5, (full.x() + 0.5) * sx, 1e-9);
    EXPECT_NEAR(small.y() + 0.5, (full.y() + 0.5) * sy, 1e-9);
  }
  EXPECT_EQ(scaled(2, 2), 1);
}

}  // namespace
}  // namespace vantage
