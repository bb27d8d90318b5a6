// `vantage reconstruct` on folders laid out as people keep photos: shoots
// in subfolders, and photos from two cameras in one folder.
#include <gtest/gtest.h>

#include <cmath>
#include <filesystem>
#include <fstream>
#include <nlohmann/json.hpp>
#include <opencv2/imgcodecs.hpp>
#include <opencv2/imgproc.hpp>
#include <set>

// exiv2 0.27's headers use std::auto_ptr, deprecated since C++11.
#pragma GCC diagnostic push
#pragma GCC diagnostic ignored "-Wdeprecated-declarations"
#include <exiv2/exiv2.hpp>
#pragma GCC diagnostic pop

#include "datasets/evaluation.h"
#include "datasets/ground_truth.h"
#include "io/models/colmap_model.h"
#include "tests/support/vantage_cli.h"

namespace vantage {
namespace {

namespace fs = std::filesystem;

const std::string kSample =
    std::string(VANTAGE_SOURCE_DIR) + "/datasets/sample/fountain-P11";

nlohmann::json ReadReport(const fs::path& out) {
  std::ifstream in(out / "report.json");
  return nlohmann::json::parse(in);
}

// Pose errors of a model against the sample's ground truth, the images
// matched by their file name whatever folder they sit in.
std::optional<PoseEvaluation> EvaluateAgainstSample(const fs::path& out) {
  const Reconstruction model = ReadColmapText((out / "sparse").string());
  std::map<std::string, Pose> poses;
  for (const auto& [id, image] : model.images()) {
    poses[fs::path(image.name).filename().string()] = image.pose;
  }
  std::map<std::string, GroundTruthPose> truth;
  for (const auto& [name, gt] : ReadStrechaGroundTruth(kSample + "/gt")) {
    truth[name] = gt.pose;
  }
  return EvaluatePoses(poses, truth);
}

TEST(FolderCli, ImagesInSubfoldersAreNamedByTheirRelativePath) {
  const fs::path dir = testing::MakeTempDir("subfolders");
  fs::create_directories(dir / "images/north");
  fs::create_directories(dir / "images/south/day2");
  // Six of the sample's photos (15 pairs instead of 55): what is tested is
  // the naming, and six keep the accuracy check meaningful.
  for (int i = 0; i < 6; ++i) {
    char name[16];
    std::snprintf(name, sizeof name, "%04d.jpg", i);
    const fs::path to =
        i < 3 ? dir / "images/north" / name : dir / "images/south/day2" / name;
    fs::copy_file(kSample + "/images/" + name, to);
  }
  const fs::path out = dir / "out";
  const testing::CommandRun run = testing::RunVantage(
      "reconstruct " + (dir / "images").string() + " -o " + out.string() +
      " --intrinsics " + testing::IntrinsicsFromK(kSample + "/K.txt") +
      " --quiet");
  ASSERT_EQ(run.exit_code, 0) << run.output;
  const nlohmann::json report = ReadReport(out);
  EXPECT_EQ(report["images_registered"], 6);
  std::set<std::string> names;
  for (const auto& image : report["models"][0]["images"]) {
    names.insert(image["name"].get<std::string>());
  }
  EXPECT_TRUE(names.count("north/0000.jpg"));
  EXPECT_TRUE(names.count("south/day2/0005.jpg"));
  const auto eval = EvaluateAgainstSample(out);
  ASSERT_TRUE(eval.has_value());
  EXPECT_EQ(eval->missing.size(), 11u - 6u);  // the five not copied
  EXPECT_LT(eval->median_rotation_deg, 0.2);
  // A second run finds the workspace's images by the same names.
  const testing::CommandRun again = testing::RunVantage(
      "reconstruct " + (dir / "images").string() + " -o " + out.string() +
      " --intrinsics " + testing::IntrinsicsFromK(kSample + "/K.txt") +
      " --overwrite");
  ASSERT_EQ(again.exit_code, 0) << again.output;
  EXPECT_NE(again.output.find("skipped 6 already extracted"), std::string::npos)
      << again.output;
  fs::remove_all(dir);
}

// Writes the EXIF a camera would: make, model, focal length and its 35 mm
// equivalent.
void WriteExif(const fs::path& path, const std::string& model, double focal_mm,
               int focal_35mm) {
  auto image = Exiv2::ImageFactory::open(path.string());
  ASSERT_TRUE(image.get() != nullptr);
  image->readMetadata();
  Exiv2::ExifData& exif = image->exifData();
  exif["Exif.Image.Make"] = "VantageTest";
  exif["Exif.Image.Model"] = model;
  exif["Exif.Photo.FocalLength"] =
      Exiv2::Rational(static_cast<int>(std::lround(focal_mm * 10)), 10);
  exif["Exif.Photo.FocalLengthIn35mmFilm"] = static_cast<uint16_t>(focal_35mm);
  image->writeMetadata();
}

TEST(FolderCli, PhotosFromTwoCamerasGetTwoSetsOfIntrinsics) {
  const fs::path dir = testing::MakeTempDir("two_cameras");
  fs::create_directories(dir / "images");
  // The sample's focal length is 919.8 px over 1024 px: 32.3 mm in 35 mm
  // terms. Camera B's photos are smaller (800 px), so its focal length in
  // pixels is 718.6: one folder, two cameras.
  for (int i = 0; i <= 10; ++i) {
    char name[16];
    std::snprintf(name, sizeof name, "%04d.jpg", i);
    const fs::path to = dir / "images" / name;
    if (i % 2 == 0) {
      fs::copy_file(kSample + "/images/" + name, to);
      WriteExif(to, "CamA", 5.8, 32);
    } else {
      const cv::Mat full = cv::imread(kSample + "/images/" + name);
      ASSERT_FALSE(full.empty());
      cv::Mat small;
      cv::resize(full, small, cv::Size(800, 533), 0, 0, cv::INTER_AREA);
      ASSERT_TRUE(
          cv::imwrite(to.string(), small, {cv::IMWRITE_JPEG_QUALITY, 95}));
      WriteExif(to, "CamB", 7.1, 32);
    }
  }
  const fs::path out = dir / "out";
  const testing::CommandRun run =
      testing::RunVantage("reconstruct " + (dir / "images").string() + " -o " +
                          out.string() + " --quiet");
  ASSERT_EQ(run.exit_code, 0) << run.output;
  const nlohmann::json report = ReadReport(out);
  EXPECT_EQ(report["images_registered"], 11) << run.output;
  const nlohmann::json& cameras = report["models"][0]["cameras"];
  ASSERT_EQ(cameras.size(), 2u) << cameras.dump(1);
  std::set<int> widths;
  for (const auto& c : cameras) {
    const int width = c["width"];
    widths.insert(width);
    const double truth = 919.8266666666666 * width / 1024.0;
    const double focal = c["params"][0];
    std::cout << "camera " << c["camera_id"] << ": " << width
              << " px wide, focal " << focal << " px (truth " << truth << ")\n";
    EXPECT_NEAR(focal, truth, 0.03 * truth);
  }
  EXPECT_EQ(widths, (std::set<int>{800, 1024}));
  const auto eval = EvaluateAgainstSample(out);
  ASSERT_TRUE(eval.has_value());
  EXPECT_LT(eval->median_rotation_deg, 0.3);
  fs::remove_all(dir);
}

}  // namespace
}  // namespace vantage
