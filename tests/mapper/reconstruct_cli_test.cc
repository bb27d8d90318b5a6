// `vantage reconstruct` end to end, as a user runs it: the embedded sample
// against its ground truth, and the inputs that cannot give a model.
#include <gtest/gtest.h>
#include <sys/wait.h>

#include <filesystem>
#include <fstream>
#include <opencv2/imgcodecs.hpp>
#include <opencv2/imgproc.hpp>
#include <random>
#include <sstream>

#include "datasets/ground_truth.h"
#include "io/colmap_model.h"
#include "pipeline/evaluation.h"

namespace vantage {
namespace {

namespace fs = std::filesystem;

const std::string kSample =
    std::string(VANTAGE_SOURCE_DIR) + "/datasets/sample/fountain-P11";

struct CommandRun {
  int exit_code;
  std::string output;
};

CommandRun RunVantage(const std::string& args) {
  const std::string cmd = std::string(VANTAGE_BINARY) + " " + args + " 2>&1";
  CommandRun run{-1, ""};
  FILE* pipe = popen(cmd.c_str(), "r");
  char buffer[4096];
  while (fgets(buffer, sizeof buffer, pipe)) run.output += buffer;
  const int status = pclose(pipe);
  run.exit_code = WIFEXITED(status) ? WEXITSTATUS(status) : -1;
  return run;
}

fs::path TempDir(const std::string& name) {
  const fs::path dir = fs::temp_directory_path() /
                       ("vantage_" + name + "_" + std::to_string(getpid()));
  fs::remove_all(dir);
  fs::create_directories(dir);
  return dir;
}

std::string SampleIntrinsics() {
  std::ifstream in(kSample + "/K.txt");
  double k[9];
  for (double& v : k) in >> v;
  std::ostringstream s;
  s.precision(17);
  s << k[0] << "," << k[4] << "," << k[2] << "," << k[5];
  return s.str();
}

TEST(ReconstructCli, EmbeddedSampleMatchesGroundTruth) {
  const fs::path dir = TempDir("sample");
  const fs::path out = dir / "out";
  const CommandRun run =
      RunVantage("reconstruct " + kSample + "/images -o " + out.string() +
                 " --intrinsics " + SampleIntrinsics() + " --quiet");
  ASSERT_EQ(run.exit_code, 0) << run.output;
  for (const char* file : {"points.ply", "cameras.ply", "report.json",
                           "sparse/images.txt", "models/0/points.ply"}) {
    EXPECT_TRUE(fs::exists(out / file)) << file;
  }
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
  fs::remove_all(dir);
}

TEST(ReconstructCli, InputsWithoutAModelFailCleanly) {
  const fs::path dir = TempDir("bad");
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
