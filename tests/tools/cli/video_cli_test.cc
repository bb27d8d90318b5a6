// `vantage reconstruct VIDEO` end to end, as a user runs it: a synthetic
// video walked past a room corner gives a model and report.json's "video"
// section; files that are no video give one line naming them, exit code 2
// and no output folder.
#include <gtest/gtest.h>

#include <filesystem>
#include <fstream>
#include <nlohmann/json.hpp>
#include <opencv2/videoio.hpp>

#include "tests/support/synthetic_video.h"
#include "tests/support/vantage_cli.h"

namespace vantage {
namespace {

namespace fs = std::filesystem;
using testing::CommandRun;
using testing::RunVantage;
using testing::ScopedTempDir;

nlohmann::json ReadReport(const std::string& out) {
  std::ifstream in(out + "/report.json");
  return nlohmann::json::parse(in);
}

TEST(VideoCli, ReconstructsAVideoFromTheFramesItChose) {
  ScopedTempDir dir("video_cli");
  const std::string video = dir.Sub("synthetic.avi");
  const std::string why = testing::WriteSyntheticVideo(
      video, cv::VideoWriter::fourcc('M', 'J', 'P', 'G'),
      testing::LinearPath(90), 640, 480);
  if (!why.empty()) GTEST_SKIP() << why;
  const std::string out = dir.Sub("out");
  const CommandRun run = RunVantage("reconstruct " + video + " -o " + out +
                                    " --threads 2 --quiet");
  ASSERT_EQ(run.exit_code, 0) << run.output;
  // Quiet: no progress lines.
  EXPECT_EQ(run.output.find("video:"), std::string::npos) << run.output;
  EXPECT_TRUE(fs::is_regular_file(out + "/sparse/images.txt"));
  EXPECT_TRUE(fs::is_regular_file(out + "/points.ply"));

  const nlohmann::json report = ReadReport(out);
  const nlohmann::json& v = report["video"];
  ASSERT_TRUE(v.is_object()) << report.dump(1);
  EXPECT_EQ(v["source"], video);
  EXPECT_EQ(v["frames_decoded"], 90);
  const size_t kept = v["frames_kept"];
  EXPECT_GE(kept, 6u);
  EXPECT_LE(kept, 30u);
  EXPECT_EQ(v["time_stamps_kept_s"].size(), kept);
  EXPECT_EQ(v["kept"].size(), kept);
  EXPECT_EQ(v["rule"]["name"], "parallax-and-sharpness");
  EXPECT_TRUE(v["rule"].contains("target_parallax"));
  EXPECT_FALSE(v["reused"].get<bool>());
  // One camera, sequential neighbours.
  EXPECT_EQ(report["options"]["features"]["single_camera"], "true");
  EXPECT_EQ(report["stages"]["matching"]["selection"], "sequential");
  EXPECT_EQ(report["images_total"], kept);
  const size_t registered = report["images_registered"];
  std::cout << "synthetic video: " << kept << " of 90 frames kept, "
            << registered << " registered, " << report["models"].size()
            << " model(s), mean reprojection error "
            << report["mean_reprojection_error_px"] << " px\n";
  EXPECT_GE(registered, kept * 8 / 10);
  EXPECT_EQ(report["models"][0]["cameras"].size(), 1u);
  // The frames stay in the workspace, named by their frame index.
  const std::string workspace = out + ".workspace";
  EXPECT_TRUE(fs::is_regular_file(workspace + "/frames.json"));
  EXPECT_TRUE(fs::is_regular_file(workspace + "/frames/" +
                                  v["kept"][1]["name"].get<std::string>()));

  // A re-run reuses the frames (and the features and matches).
  const CommandRun again = RunVantage("reconstruct " + video + " -o " + out +
                                      " --threads 2 --quiet --overwrite");
  ASSERT_EQ(again.exit_code, 0) << again.output;
  EXPECT_TRUE(ReadReport(out)["video"]["reused"].get<bool>());
}

// `run`'s output is one line naming `file`.
void ExpectOneLineNaming(const CommandRun& run, const std::string& file) {
  EXPECT_EQ(run.exit_code, 2) << run.output;
  EXPECT_NE(run.output.find(file + ": "), std::string::npos) << run.output;
  ASSERT_FALSE(run.output.empty());
  EXPECT_EQ(run.output.find('\n'), run.output.size() - 1) << run.output;
}

TEST(VideoCli, AFileThatIsNoVideoIsOneLineAndLeavesNothing) {
  ScopedTempDir dir("video_bad");
  std::vector<std::string> files;
  {
    std::ofstream garbage(dir.Sub("garbage.mp4"), std::ios::binary);
    for (int i = 0; i < 20000; ++i) garbage.put(static_cast<char>(i * 7919));
    files.push_back(dir.Sub("garbage.mp4"));
  }
  std::ofstream(dir.Sub("empty.mp4"));
  files.push_back(dir.Sub("empty.mp4"));
  // An MP4 cut short: FFmpeg's writer puts the index (moov) at the end.
  const std::string whole = dir.Sub("whole.mp4");
  if (testing::WriteSyntheticVideo(whole,
                                   cv::VideoWriter::fourcc('m', 'p', '4', 'v'),
                                   testing::LinearPath(30), 320, 240)
          .empty()) {
    std::ifstream in(whole, std::ios::binary);
    const std::string bytes((std::istreambuf_iterator<char>(in)),
                            std::istreambuf_iterator<char>());
    std::ofstream(dir.Sub("truncated.mp4"), std::ios::binary)
        << bytes.substr(0, bytes.size() / 3);
    files.push_back(dir.Sub("truncated.mp4"));
  } else {
    std::cout << "no mp4v writer: the truncated MP4 is left out\n";
  }
  for (const std::string& file : files) {
    const std::string out = dir.Sub("out");
    const CommandRun run = RunVantage("reconstruct " + file + " -o " + out);
    std::cout << run.output;
    ExpectOneLineNaming(run, file);
    EXPECT_NE(run.output.find("not a video"), std::string::npos) << run.output;
    EXPECT_FALSE(fs::exists(out));
    EXPECT_FALSE(fs::exists(out + ".workspace"));
  }
}

}  // namespace
}  // namespace vantage
