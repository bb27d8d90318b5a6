// `vantage reconstruct` end to end, as a user runs it: the embedded sample
// against its ground truth, and the inputs that cannot give a model.
#include <gtest/gtest.h>
#include <sys/wait.h>

#include <algorithm>
#include <filesystem>
#include <fstream>
#include <nlohmann/json.hpp>
#include <opencv2/imgcodecs.hpp>
#include <opencv2/imgproc.hpp>
#include <random>
#include <sstream>

#include "datasets/evaluation.h"
#include "datasets/ground_truth.h"
#include "io/models/colmap_model.h"
#include "tests/support/vantage_cli.h"

namespace vantage {
namespace {

namespace fs = std::filesystem;

const std::string kSample =
    std::string(VANTAGE_SOURCE_DIR) + "/datasets/sample/fountain-P11";

using testing::CommandRun;
using testing::MakeTempDir;
using testing::RunVantage;

std::string SampleIntrinsics() {
  return testing::IntrinsicsFromK(kSample + "/K.txt");
}

// preview.png (a 2x2 orbit of the model) shows the points and the red
// camera frusta.
void ExpectPreviewShowsTheScene(const std::string& path) {
  const cv::Mat preview = cv::imread(path, cv::IMREAD_COLOR);
  ASSERT_FALSE(preview.empty()) << path;
  const cv::Vec3b background = preview.at<cv::Vec3b>(0, 0);
  size_t scene = 0, red = 0;
  for (int y = 0; y < preview.rows; ++y) {
    for (int x = 0; x < preview.cols; ++x) {
      const cv::Vec3b p = preview.at<cv::Vec3b>(y, x);
      const cv::Vec3i d = cv::Vec3i(p) - cv::Vec3i(background);
      scene += std::max({std::abs(d[0]), std::abs(d[1]), std::abs(d[2])}) > 12;
      red += p[2] > 180 && p[1] < 60 && p[0] < 60;
    }
  }
  const double share = static_cast<double>(scene) / preview.total();
  std::cout << "preview.png: " << 100 * share << " % not background, " << red
            << " red pixels\n";
  // Measured: 58 % (the wall's sparse cloud drawn as a surface, framed on
  // its dense part; the rest is sky and the open sides) and about 15,000
  // red pixels (the cameras in front of the wall).
  EXPECT_GT(share, 0.5);
  EXPECT_GT(red, 2000u);
}

// The sample's model in `out`: every image registered, poses within the
// issue's bounds of the ground truth.
void ExpectSampleModelMatchesGroundTruth(const fs::path& out) {
  const Reconstruction model = ReadColmapText((out / "sparse").string());
  EXPECT_EQ(model.images().size(), 11u);
  EXPECT_GT(model.points().size(), 3000u);
  std::map<std::string, Pose> poses;
  for (const auto& [id, image] : model.images()) poses[image.name] = image.pose;
  std::map<std::string, GroundTruthPose> truth;
  for (const auto& [name, gt] : ReadStrechaGroundTruth(kSample + "/gt")) {
    truth[name] = gt.pose;
  }
  const auto eval = EvaluatePoses(poses, truth);
  ASSERT_TRUE(eval.has_value());
  std::cout << "sample: median rotation error " << eval->median_rotation_deg
            << " deg, median position error "
            << 100 * eval->median_position / eval->scene_extent
            << " % of the extent\n";
  EXPECT_TRUE(eval->missing.empty());
  EXPECT_LT(eval->median_rotation_deg, 0.2);
  EXPECT_LT(eval->median_position, 0.01 * eval->scene_extent);
}

TEST(ReconstructCli, EmbeddedSampleMatchesGroundTruth) {
  const fs::path dir = MakeTempDir("sample");
  const fs::path out = dir / "out";
  const CommandRun run =
      RunVantage("reconstruct " + kSample + "/images -o " + out.string() +
                 " --intrinsics " + SampleIntrinsics() + " --quiet");
  ASSERT_EQ(run.exit_code, 0) << run.output;
  for (const char* file :
       {"points.ply", "cameras.ply", "report.json", "sparse/images.txt",
        "models/0/points.ply", "preview.png"}) {
    EXPECT_TRUE(fs::exists(out / file)) << file;
  }
  ExpectPreviewShowsTheScene((out / "preview.png").string());
  ExpectSampleModelMatchesGroundTruth(out);
  fs::remove_all(dir);
}

// --mapper global on the same sample: the same bounds, report.json says
// which mapper ran, and the model came from the global steps.
TEST(ReconstructCli, GlobalMapperOnTheSampleMatchesGroundTruth) {
  const fs::path dir = MakeTempDir("sample-global");
  const fs::path out = dir / "out";
  const CommandRun run = RunVantage(
      "reconstruct " + kSample + "/images -o " + out.string() +
      " --intrinsics " + SampleIntrinsics() + " --mapper global --quiet");
  ASSERT_EQ(run.exit_code, 0) << run.output;
  ExpectSampleModelMatchesGroundTruth(out);
  std::ifstream in(out / "report.json");
  const nlohmann::json report = nlohmann::json::parse(in);
  EXPECT_EQ(report["options"]["mapper"]["kind"], "global");
  EXPECT_EQ(report["options"]["mapper"]["used"], "global");
  EXPECT_NE(
      report["models"][0]["origin"].get<std::string>().find("global mapper"),
      std::string::npos);
  EXPECT_EQ(report["models"][0]["pair_rotation_agreement"]["all_pairs"]["count"]
                    .get<int>() > 0,
            true);
  // `vantage map` on that workspace: the incremental mapper on the same
  // features and matches, nothing extracted or matched again.
  const fs::path again = dir / "again";
  const CommandRun map =
      RunVantage("map " + kSample + "/images -w " + out.string() +
                 ".workspace -o " + again.string() + " --intrinsics " +
                 SampleIntrinsics() + " --mapper incremental --quiet");
  ASSERT_EQ(map.exit_code, 0) << map.output;
  ExpectSampleModelMatchesGroundTruth(again);
  std::ifstream in_again(again / "report.json");
  const nlohmann::json again_report = nlohmann::json::parse(in_again);
  EXPECT_EQ(again_report["options"]["mapper"]["used"], "incremental");
  EXPECT_EQ(again_report["stages"]["features"]["images_extracted"], 0);
  // A wrong value is refused before anything runs.
  const CommandRun bad =
      RunVantage("reconstruct " + kSample + "/images -o " +
                 (dir / "bad").string() + " --mapper hierarchical --quiet");
  EXPECT_NE(bad.exit_code, 0);
  EXPECT_NE(bad.output.find("--mapper"), std::string::npos) << bad.output;
  EXPECT_FALSE(fs::exists(dir / "bad"));
  fs::remove_all(dir);
}

// --seed reaches every RANSAC (verification and registration) and
// --loss-scale every bundle adjustment, as report.json records; another
// seed and a wider Huber kernel still give a model within the bounds.
TEST(ReconstructCli, SeedAndLossScaleReachTheStagesAndStillGiveTheModel) {
  const fs::path dir = MakeTempDir("seed");
  const fs::path out = dir / "out";
  const CommandRun run =
      RunVantage("reconstruct " + kSample + "/images -o " + out.string() +
                 " --intrinsics " + SampleIntrinsics() +
                 " --seed 7 --loss-scale 2 --quiet");
  ASSERT_EQ(run.exit_code, 0) << run.output;
  std::ifstream in(out / "report.json");
  const nlohmann::json report = nlohmann::json::parse(in);
  const nlohmann::json& options = report.at("options");
  EXPECT_EQ(options.at("mapper").at("seed"), 7);
  EXPECT_EQ(options.at("mapper").at("loss_scale_px"), 2.0);
  EXPECT_EQ(options.at("matching").at("seed"), "7");
  ExpectSampleModelMatchesGroundTruth(out);

  // A kernel that does not bend is refused before anything is written.
  const CommandRun bad =
      RunVantage("reconstruct " + kSample + "/images -o " +
                 (dir / "bad").string() + " --loss-scale 0 --quiet");
  EXPECT_NE(bad.exit_code, 0);
  EXPECT_NE(bad.output.find("--loss-scale"), std::string::npos) << bad.output;
  EXPECT_FALSE(fs::exists(dir / "bad"));
  fs::remove_all(dir);
}

TEST(ReconstructCli, InputsWithoutAModelFailCleanly) {
  const fs::path dir = MakeTempDir("bad");
  // An empty folder.
  fs::create_directories(dir / "empty");
  CommandRun run = RunVantage("reconstruct " + (dir / "empty").string() +
                              " -o " + (dir / "out1").string());
  EXPECT_EQ(run.exit_code, 2) << run.output;
  EXPECT_NE(run.output.find("no images"), std::string::npos) << run.output;
  EXPECT_FALSE(fs::exists(dir / "out1"));

  // A single image.
  fs::create_directories(dir / "single");
  fs::copy_file(kSample + "/images/0000.jpg", dir / "single/0000.jpg");
  run = RunVantage("reconstruct " + (dir / "single").string() + " -o " +
                   (dir / "out2").string());
  EXPECT_EQ(run.exit_code, 2) << run.output;
  EXPECT_NE(run.output.find("only one image"), std::string::npos);
  EXPECT_FALSE(fs::exists(dir / "out2"));

  // Two unrelated images: a photo and random texture.
  fs::create_directories(dir / "unrelated");
  fs::copy_file(kSample + "/images/0000.jpg", dir / "unrelated/0000.jpg");
  cv::Mat noise(683, 1024, CV_8UC3);
  cv::randu(noise, 0, 255);
  cv::GaussianBlur(noise, noise, cv::Size(5, 5), 1.5);
  cv::imwrite((dir / "unrelated/noise.png").string(), noise);
  run = RunVantage("reconstruct " + (dir / "unrelated").string() + " -o " +
                   (dir / "out3").string() + " --quiet");
  EXPECT_EQ(run.exit_code, 3) << run.output;
  EXPECT_NE(run.output.find("no model could be built"), std::string::npos)
      << run.output;
  EXPECT_FALSE(fs::exists(dir / "out3"));
  for (const auto& entry : fs::directory_iterator(dir)) {
    EXPECT_EQ(entry.path().filename().string().find(".partial"),
              std::string::npos)
        << "left behind: " << entry.path();
  }
  fs::remove_all(dir);
}

}  // namespace
}  // namespace vantage
