// Frames of a video file in decoding order, each with its index and time
// stamp, through OpenCV's FFmpeg backend (cv::VideoCapture with
// cv::CAP_FFMPEG: MP4, MOV, AVI, MKV, WebM... whatever FFmpeg decodes).
// The backend is named explicitly so that the formats accepted do not
// depend on which other backends this OpenCV happens to carry.
#pragma once

#include <cstdint>
#include <memory>
#include <opencv2/core.hpp>
#include <string>

namespace cv {
class VideoCapture;
}

namespace vantage {

struct VideoInfo {
  std::string path;
  int width = 0;  // of the decoded frames (FFmpeg applies the rotation)
  int height = 0;
  double fps = 0;  // as declared by the container; 0 if it declares none
  // What the container declares; the frames actually decoded may be fewer
  // (a truncated file) or differ slightly (variable frame rate).
  int64_t declared_frames = 0;
};

struct VideoFrame {
  int64_t index = 0;  // 0, 1, ... in decoding order
  double time_s = 0;  // presentation time stamp, seconds from the start
  cv::Mat image;      // 8-bit BGR
};

class VideoReader {
 public:
  // Opens `path` and decodes its first frame. Throws InputError "PATH: not
  // a video OpenCV's FFmpeg backend can decode (...)" for a missing,
  // garbage or truncated file, so that nothing is written for it.
  explicit VideoReader(const std::string& path);
  ~VideoReader();
  VideoReader(const VideoReader&) = delete;
  VideoReader& operator=(const VideoReader&) = delete;

  const VideoInfo& info() const { return info_; }
  // The next frame; false at the end of the stream (or where a damaged
  // stream stops decoding).
  bool Read(VideoFrame* frame);

 private:
  bool Decode(VideoFrame* frame);  // the next frame from the stream

  VideoInfo info_;
  std::unique_ptr<cv::VideoCapture> capture_;
  VideoFrame first_;  // decoded by the constructor, handed out first
  bool first_pending_ = true;
  int64_t next_index_ = 0;  // of the next frame Decode() returns
  double last_time_s_ = -1;
};

// Whether `path` names a video by its extension (.mp4 .mov .avi .mkv
// .webm .m4v .mpg .mpeg .wmv .flv .3gp .ts .mts, any case).
bool HasVideoExtension(const std::string& path);

}  // namespace vantage
