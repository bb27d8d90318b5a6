// Folders from which no model can be built for a reason a person can act
// on: blank pictures, thumbnails, copies of one photo, a panorama turned on
// the spot. Each must end with that reason, not the mapper's "no verified
// pair", in the log, the final error and report.json.
#include <gtest/gtest.h>

#include <Eigen/Geometry>
#include <filesystem>
#include <fstream>
#include <nlohmann/json.hpp>
#include <opencv2/core.hpp>
#include <opencv2/imgcodecs.hpp>
#include <opencv2/imgproc.hpp>

#include "datasets/ground_truth.h"
#include "tests/pipeline/stages/pipeline_test_util.h"

namespace vantage::testing {
namespace {

namespace fs = std::filesystem;

const std::string kSample =
    std::string(VANTAGE_SOURCE_DIR) + "/datasets/sample/fountain-P11";

size_t Count(const std::string& text, const std::string& part) {
  size_t n = 0;
  for (size_t at = text.find(part); at != std::string::npos;
       at = text.find(part, at + 1)) {
    ++n;
  }
  return n;
}

std::string SampleIntrinsics() {
  const Eigen::Matrix3d K = ReadKMatrix(kSample + "/K.txt");
  return std::to_string(K(0, 0)) + "," + std::to_string(K(1, 1)) + "," +
         std::to_string(K(0, 2)) + "," + std::to_string(K(1, 2));
}

ChildResult Reconstruct(const TempDir& dir, const std::string& images,
                        std::vector<std::string> extra = {}) {
  std::vector<std::string> args = {"reconstruct", images, "-o", dir.Sub("out")};
  args.insert(args.end(), extra.begin(), extra.end());
  return RunVantage(args);
}

TEST(DegenerateFolders, BlankImagesSayBlank) {
  TempDir dir;
  fs::create_directories(dir.Sub("images"));
  // Black, white and a lens-cap frame: dark grey with sensor noise of one
  // grey level.
  cv::imwrite(dir.Sub("images/black.png"),
              cv::Mat(480, 640, CV_8UC3, cv::Scalar::all(0)));
  cv::imwrite(dir.Sub("images/white.jpg"),
              cv::Mat(480, 640, CV_8UC3, cv::Scalar::all(255)));
  cv::Mat cap(480, 640, CV_8UC1);
  cv::theRNG().state = 7;
  cv::randn(cap, 12, 1);
  cv::imwrite(dir.Sub("images/lens_cap.png"), cap);
  const ChildResult run = Reconstruct(dir, dir.Sub("images"));
  EXPECT_EQ(run.exit_code, 2) << run.out;
  // Black and white in the log, and the first of them again in the error.
  EXPECT_EQ(Count(run.out, ": no features: the image is blank (contrast 0.0%)"),
            3u)
      << run.out;
  EXPECT_TRUE(
      Contains(run.out, "lens_cap.png: no features: the image is blank"))
      << run.out;
  EXPECT_EQ(Count(run.out, "the image is blank"), 4u)  // 3 lines + the error
      << run.out;
  EXPECT_FALSE(Contains(run.out, "verified pair")) << run.out;
  EXPECT_FALSE(fs::exists(dir.Sub("out")));
}

TEST(DegenerateFolders, TinyImagesSayTooSmallWithTheMinimum) {
  TempDir dir;
  fs::create_directories(dir.Sub("images"));
  const cv::Mat photo = cv::imread(kSample + "/images/0000.jpg");
  for (int i = 0; i < 3; ++i) {
    cv::Mat tiny;
    cv::resize(photo(cv::Rect(100 * i, 0, 600, 400)), tiny, cv::Size(48, 32), 0,
               0, cv::INTER_AREA);
    cv::imwrite(dir.Sub("images/thumb" + std::to_string(i) + ".png"), tiny);
  }
  const ChildResult run = Reconstruct(dir, dir.Sub("images"));
  EXPECT_EQ(run.exit_code, 2) << run.out;
  EXPECT_EQ(Count(run.out, "too small for features: 48x32 px, only "), 4u)
      << run.out;
  EXPECT_TRUE(Contains(run.out, "(at least 88 px on the shorter side)"))
      << run.out;
}

TEST(DegenerateFolders, CopiesOfOnePhotoNameTheOriginal) {
  TempDir dir;
  fs::create_directories(dir.Sub("images"));
  fs::copy_file(kSample + "/images/0004.jpg", dir.Sub("images/a.jpg"));
  fs::copy_file(kSample + "/images/0004.jpg", dir.Sub("images/b.jpg"));
  // Re-encoded: the same picture, other bytes.
  cv::imwrite(dir.Sub("images/c.jpg"), cv::imread(kSample + "/images/0004.jpg"),
              {cv::IMWRITE_JPEG_QUALITY, 80});
  const ChildResult run = Reconstruct(dir, dir.Sub("images"), {"--quiet"});
  EXPECT_EQ(run.exit_code, 3) << run.out;
  EXPECT_TRUE(Contains(run.out, "a.jpg: identical to b.jpg")) << run.out;
  EXPECT_TRUE(Contains(run.out, "b.jpg: identical to a.jpg")) << run.out;
  EXPECT_TRUE(Contains(run.out, "c.jpg: identical to a.jpg")) << run.out;
  EXPECT_TRUE(Contains(run.out, "no model could be built from " +
                                    dir.Sub("images") + ": identical to "))
      << run.out;
}

// Views of one photo as a camera turning about its centre would take
// them: x' = K R K^-1 x, with the sample's K.
cv::Mat Turned(const cv::Mat& photo, const Eigen::Matrix3d& K, double yaw_deg,
               double pitch_deg) {
  const Eigen::Matrix3d R =
      (Eigen::AngleAxisd(yaw_deg * M_PI / 180, Eigen::Vector3d::UnitY()) *
       Eigen::AngleAxisd(pitch_deg * M_PI / 180, Eigen::Vector3d::UnitX()))
          .toRotationMatrix();
  const Eigen::Matrix3d H = K * R * K.inverse();
  cv::Mat h(3, 3, CV_64F);
  for (int r = 0; r < 3; ++r) {
    for (int c = 0; c < 3; ++c) h.at<double>(r, c) = H(r, c);
  }
  cv::Mat turned;
  cv::warpPerspective(photo, turned, h, photo.size(), cv::INTER_LINEAR);
  return turned;
}

TEST(DegenerateFolders, APanoramaSaysTheCameraOnlyRotated) {
  TempDir dir;
  fs::create_directories(dir.Sub("images"));
  const cv::Mat photo = cv::imread(kSample + "/images/0005.jpg");
  const Eigen::Matrix3d K = ReadKMatrix(kSample + "/K.txt");
  const double turns[3][2] = {{0, 0}, {8, 1}, {-6, -2}};
  for (int i = 0; i < 3; ++i) {
    cv::imwrite(dir.Sub("images/pano" + std::to_string(i) + ".jpg"),
                Turned(photo, K, turns[i][0], turns[i][1]));
  }
  const ChildResult run = Reconstruct(
      dir, dir.Sub("images"), {"--intrinsics", SampleIntrinsics(), "--quiet"});
  EXPECT_EQ(run.exit_code, 3) << run.out;
  EXPECT_TRUE(Contains(run.out,
                       "the camera only rotated about one point (a panorama): "
                       "no baseline to triangulate"))
      << run.out;
}

TEST(DegenerateFolders, ReportNamesTheBlankImageOfAGoodFolder) {
  TempDir dir;
  fs::create_directories(dir.Sub("images"));
  // Three neighbouring views of the sample: a model in seconds.
  for (const char* name : {"0004.jpg", "0005.jpg", "0006.jpg"}) {
    fs::copy_file(kSample + "/images/" + name,
                  dir.Sub(std::string("images/") + name));
  }
  cv::imwrite(dir.Sub("images/zz_black.png"),
              cv::Mat(683, 1024, CV_8UC3, cv::Scalar::all(0)));
  const ChildResult run = Reconstruct(
      dir, dir.Sub("images"), {"--intrinsics", SampleIntrinsics(), "--quiet"});
  ASSERT_EQ(run.exit_code, 0) << run.out;
  std::ifstream in(dir.Sub("out/report.json"));
  const nlohmann::json report = nlohmann::json::parse(in);
  bool found = false;
  for (const auto& image : report["images_not_registered"]) {
    if (image["name"] == "zz_black.png") {
      found = true;
      EXPECT_EQ(image["reason"],
                "no features: the image is blank (contrast 0.0%)");
    }
  }
  EXPECT_TRUE(found) << report["images_not_registered"].dump();
  EXPECT_EQ(report["images_registered"], 3);
}

}  // namespace
}  // namespace vantage::testing
