// A video's frames chosen into a workspace (pipeline/stages/
// video_frames_stage.h) on synthetic videos whose motion is known exactly
// (tests/support/synthetic_video.h): how many frames the parallax says, at
// two resolutions and two speeds, none on a standstill, the frames and
// their time stamps on disk, and a workspace reused or refused.
#include "pipeline/stages/video_frames_stage.h"

#include <gtest/gtest.h>

#include <cmath>
#include <filesystem>
#include <fstream>
#include <opencv2/imgcodecs.hpp>
#include <opencv2/videoio.hpp>
#include <sstream>

#include "pipeline/base/error.h"
#include "tests/support/synthetic_video.h"
#include "tests/support/temp_dir.h"

namespace vantage {
namespace {

namespace fs = std::filesystem;
using testing::ScopedTempDir;

const int kMjpg = cv::VideoWriter::fourcc('M', 'J', 'P', 'G');

VideoFramesStageSummary ChooseFrames(const std::string& video,
                                     const std::string& workspace,
                                     VideoFrameOptions options = {}) {
  std::ostringstream log;
  return RunVideoFramesStage({video, workspace, options, ProgressMode::kQuiet},
                             log);
}

// What the rule should keep for a path: about one frame per target of
// true parallax, plus the first (the end adds at most one more).
double ExpectedFrames(const std::vector<double>& path, int width, int height) {
  const testing::SyntheticRoom room;
  const double parallax = testing::TrueParallax(room, path, width, height);
  return 1 + parallax / KeyframeOptions().target_parallax;
}

TEST(VideoFramesStage, KeepsFramesByParallaxAtAnyResolution) {
  const std::vector<double> path = testing::LinearPath(120);
  size_t kept_at[2] = {0, 0};
  const int sizes[2][2] = {{320, 240}, {960, 540}};
  for (int k = 0; k < 2; ++k) {
    const int width = sizes[k][0], height = sizes[k][1];
    ScopedTempDir dir("video_stage");
    const std::string video = dir.Sub("walk.avi");
    const std::string why =
        testing::WriteSyntheticVideo(video, kMjpg, path, width, height);
    if (!why.empty()) GTEST_SKIP() << why;
    const VideoFramesStageSummary s = ChooseFrames(video, dir.Sub("ws"));
    const VideoFrames& v = s.frames;
    const double expected = ExpectedFrames(path, width, height);
    std::cout << width << "x" << height << ": " << v.kept.size()
              << " frames kept of " << v.decoded_frames << ", parallax "
              << v.total_parallax << " (true "
              << (expected - 1) * KeyframeOptions().target_parallax
              << "), expected about " << expected << " frames\n";
    EXPECT_FALSE(s.reused);
    EXPECT_EQ(v.decoded_frames, 120);
    EXPECT_EQ(v.width, width);
    EXPECT_EQ(v.collapses, 0);
    EXPECT_NEAR(v.kept.size(), expected, std::max(2.0, 0.2 * expected));
    kept_at[k] = v.kept.size();

    // The frames on disk, at the video's size, and their record.
    for (const KeptVideoFrame& f : v.kept) {
      const cv::Mat frame = cv::imread(v.frames_dir + "/" + f.name);
      ASSERT_FALSE(frame.empty()) << f.name;
      EXPECT_EQ(frame.size(), cv::Size(width, height));
      EXPECT_NEAR(f.time_s, f.index / 30.0, 1e-6);
    }
    size_t files = 0;
    for (const auto& entry : fs::directory_iterator(v.frames_dir)) {
      files += entry.path().extension() == ".png";
    }
    EXPECT_EQ(files, v.kept.size());
    std::ifstream in(dir.Sub("ws/frames.json"));
    const nlohmann::json record = nlohmann::json::parse(in);
    EXPECT_EQ(record["frames_kept"], v.kept.size());
    EXPECT_EQ(record["frames_decoded"], 120);
    EXPECT_EQ(record["time_stamps_kept_s"].size(), v.kept.size());
    EXPECT_EQ(record["rule"]["target_parallax"],
              KeyframeOptions().target_parallax);
  }
  // The same motion keeps about the same frames at a ninth of the pixels.
  EXPECT_NEAR(static_cast<double>(kept_at[0]), kept_at[1],
              std::max(2.0, 0.2 * kept_at[1]));
}

TEST(VideoFramesStage, TwiceTheSpeedKeepsAboutTheSameFramesNotHalf) {
  size_t kept[2];
  const int lengths[2] = {120, 60};
  for (int k = 0; k < 2; ++k) {
    ScopedTempDir dir("video_speed");
    const std::string video = dir.Sub("walk.avi");
    const std::string why = testing::WriteSyntheticVideo(
        video, kMjpg, testing::LinearPath(lengths[k]), 320, 240);
    if (!why.empty()) GTEST_SKIP() << why;
    kept[k] = ChooseFrames(video, dir.Sub("ws")).frames.kept.size();
  }
  std::cout << "120 frames: " << kept[0]
            << " kept; the same path in 60: " << kept[1] << "\n";
  EXPECT_NEAR(static_cast<double>(kept[1]), kept[0],
              std::max(2.0, 0.2 * kept[0]));
}

TEST(VideoFramesStage, AStandstillKeepsNoFramesWhileTheCameraStands) {
  std::vector<double> path = testing::LinearPath(40, -1, -0.3);
  for (int i = 0; i < 40; ++i) path.push_back(-0.3);  // frames 40..79
  for (double s : testing::LinearPath(40, -0.3, 0.4)) path.push_back(s);
  ScopedTempDir dir("video_still");
  const std::string video = dir.Sub("walk.avi");
  const std::string why =
      testing::WriteSyntheticVideo(video, kMjpg, path, 320, 240);
  if (!why.empty()) GTEST_SKIP() << why;
  const VideoFrames v = ChooseFrames(video, dir.Sub("ws")).frames;
  std::string kept;
  for (const KeptVideoFrame& f : v.kept) {
    kept += std::to_string(f.index) + " ";
    EXPECT_FALSE(f.index > 40 && f.index < 80) << f.index;
  }
  std::cout << "kept: " << kept << "\n";
  EXPECT_GE(v.kept.size(), 4u);
}

TEST(VideoFramesStage, AVideoThatNeverMovesIsRefusedNamingIt) {
  ScopedTempDir dir("video_static");
  const std::string video = dir.Sub("still.avi");
  const std::string why = testing::WriteSyntheticVideo(
      video, kMjpg, std::vector<double>(30, 0.0), 320, 240);
  if (!why.empty()) GTEST_SKIP() << why;
  try {
    ChooseFrames(video, dir.Sub("ws"));
    ADD_FAILURE() << "a video standing still was accepted";
  } catch (const InputError& e) {
    EXPECT_EQ(std::string(e.what()).rfind(video + ": only 1 of 30 frames", 0),
              0u)
        << e.what();
  }
  EXPECT_FALSE(fs::exists(dir.Sub("ws/frames.json")));
}

TEST(VideoFramesStage, ReusesItsFramesAndRefusesAnotherChoice) {
  ScopedTempDir dir("video_reuse");
  const std::string video = dir.Sub("walk.avi");
  const std::string why = testing::WriteSyntheticVideo(
      video, kMjpg, testing::LinearPath(40), 320, 240);
  if (!why.empty()) GTEST_SKIP() << why;
  const VideoFramesStageSummary first = ChooseFrames(video, dir.Sub("ws"));
  const VideoFramesStageSummary again = ChooseFrames(video, dir.Sub("ws"));
  EXPECT_TRUE(again.reused);
  ASSERT_EQ(again.frames.kept.size(), first.frames.kept.size());
  for (size_t i = 0; i < first.frames.kept.size(); ++i) {
    EXPECT_EQ(again.frames.kept[i].index, first.frames.kept[i].index);
    EXPECT_EQ(again.frames.kept[i].time_s, first.frames.kept[i].time_s);
  }
  // A lost frame file: chosen and written again, the same frames.
  fs::remove(first.frames.frames_dir + "/" + first.frames.kept[1].name);
  const VideoFramesStageSummary redone = ChooseFrames(video, dir.Sub("ws"));
  EXPECT_FALSE(redone.reused);
  EXPECT_EQ(redone.frames.kept.size(), first.frames.kept.size());
  // Another rule would give other frames than the workspace's features.
  VideoFrameOptions denser;
  denser.keyframes.target_parallax = 0.02;
  EXPECT_THROW(ChooseFrames(video, dir.Sub("ws"), denser), InputError);
}

TEST(VideoFramesStage, TellsVideosFromImageFolders) {
  ScopedTempDir dir("video_input");
  std::ofstream(dir.Sub("clip.mp4")) << "x";
  std::ofstream(dir.Sub("clip")) << "x";
  std::ofstream(dir.Sub("photo.JPG")) << "x";
  EXPECT_TRUE(IsVideoInput(dir.Sub("clip.mp4")));
  EXPECT_TRUE(IsVideoInput(dir.Sub("clip")));  // the decoder decides
  EXPECT_FALSE(IsVideoInput(dir.Sub("photo.JPG")));
  EXPECT_FALSE(IsVideoInput(dir.path().string()));
  EXPECT_TRUE(IsVideoInput(dir.Sub("missing.mov")));
  EXPECT_FALSE(IsVideoInput(dir.Sub("missing-folder")));
}

}  // namespace
}  // namespace vantage
