// Decoding videos (io/video/video_reader.h) written by OpenCV's own FFmpeg
// writer, the files that are not videos, and frames kept as PNG
// (io/video/frame_writer.h).
#include "io/video/video_reader.h"

#include <gtest/gtest.h>

#include <fstream>
#include <opencv2/imgcodecs.hpp>
#include <opencv2/videoio.hpp>

#include "io/video/frame_writer.h"
#include "pipeline/base/error.h"
#include "tests/support/synthetic_video.h"
#include "tests/support/temp_dir.h"

namespace vantage {
namespace {

using testing::ScopedTempDir;

const int kMjpg = cv::VideoWriter::fourcc('M', 'J', 'P', 'G');

TEST(VideoReader, DecodesEveryFrameWithItsIndexAndTimeStamp) {
  ScopedTempDir dir("video");
  const std::string file = dir.Sub("walk.avi");
  const std::string why = testing::WriteSyntheticVideo(
      file, kMjpg, testing::LinearPath(20), 320, 240, 25);
  if (!why.empty()) GTEST_SKIP() << why;
  VideoReader reader(file);
  EXPECT_EQ(reader.info().width, 320);
  EXPECT_EQ(reader.info().height, 240);
  EXPECT_DOUBLE_EQ(reader.info().fps, 25);
  EXPECT_EQ(reader.info().declared_frames, 20);
  VideoFrame frame;
  int64_t count = 0;
  while (reader.Read(&frame)) {
    EXPECT_EQ(frame.index, count);
    EXPECT_NEAR(frame.time_s, count / 25.0, 1e-6);
    EXPECT_EQ(frame.image.type(), CV_8UC3);
    EXPECT_EQ(frame.image.size(), cv::Size(320, 240));
    ++count;
  }
  EXPECT_EQ(count, 20);
}

void ExpectRefused(const std::string& file, const std::string& why) {
  try {
    VideoReader reader(file);
    ADD_FAILURE() << file << " was opened";
  } catch (const InputError& e) {
    const std::string message = e.what();
    EXPECT_EQ(message.rfind(file + ": ", 0), 0u) << message;
    EXPECT_NE(message.find(why), std::string::npos) << message;
    EXPECT_EQ(message.find('\n'), std::string::npos) << message;
  }
}

TEST(VideoReader, FilesThatAreNoVideoAreRefusedNamingTheFile) {
  ScopedTempDir dir("video");
  std::ofstream(dir.Sub("garbage.mp4")) << std::string(5000, 'x');
  std::ofstream(dir.Sub("empty.mp4"));
  ExpectRefused(dir.Sub("garbage.mp4"), "not a video");
  ExpectRefused(dir.Sub("empty.mp4"), "not a video");
  ExpectRefused(dir.Sub("missing.mp4"), "no such video file");
}

TEST(VideoReader, NamesVideosByTheirExtension) {
  EXPECT_TRUE(HasVideoExtension("a/b.mp4"));
  EXPECT_TRUE(HasVideoExtension("clip.MOV"));
  EXPECT_TRUE(HasVideoExtension("x.webm"));
  EXPECT_FALSE(HasVideoExtension("photo.jpg"));
  EXPECT_FALSE(HasVideoExtension("folder"));
}

TEST(FrameWriter, KeepsFramesLosslesslyUnderNamesInTimeOrder) {
  EXPECT_EQ(FrameFileName(12), "frame-000012.png");
  EXPECT_LT(FrameFileName(99), FrameFileName(100));
  ScopedTempDir dir("frames");
  const cv::Mat frame = testing::MakeTexture(64, 48, 9);
  WriteFramePng(frame, dir.Sub("f.png"));
  const cv::Mat back = cv::imread(dir.Sub("f.png"), cv::IMREAD_COLOR);
  ASSERT_EQ(back.size(), frame.size());
  EXPECT_EQ(cv::norm(back, frame, cv::NORM_INF), 0);
}

}  // namespace
}  // namespace vantage
