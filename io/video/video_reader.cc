#include "io/video/video_reader.h"

#include <algorithm>
#include <cctype>
#include <cmath>
#include <cstdlib>
#include <filesystem>
#include <opencv2/imgproc.hpp>
#include <opencv2/videoio.hpp>

#include "pipeline/base/error.h"

namespace vantage {

namespace {

std::string Lower(std::string s) {
  for (char& c : s) c = static_cast<char>(std::tolower(c));
  return s;
}

}  // namespace

VideoReader::VideoReader(const std::string& path)
    : capture_(std::make_unique<cv::VideoCapture>()) {
  info_.path = path;
  const std::string not_a_video =
      path + ": not a video OpenCV's FFmpeg backend can decode";
  std::error_code error;
  if (!std::filesystem::is_regular_file(path, error)) {
    throw InputError(path + ": no such video file");
  }
  // FFmpeg's own complaints ("moov atom not found") would add lines of its
  // wording to ours, which names the file; OpenCV's FFmpeg backend reads
  // its log level once, from this variable, at its first use. A level set
  // by the user is kept (16 shows FFmpeg's errors).
  setenv("OPENCV_FFMPEG_LOGLEVEL", "-8", /*overwrite=*/0);
  bool opened = false;
  try {
    opened = capture_->open(path, cv::CAP_FFMPEG);
  } catch (const cv::Exception& e) {
    throw InputError(not_a_video + " (" + e.msg + ")");
  }
  if (!opened) {
    throw InputError(not_a_video +
                     " (no video stream: a truncated, damaged or non-video "
                     "file)");
  }
  info_.fps = capture_->get(cv::CAP_PROP_FPS);
  if (!std::isfinite(info_.fps) || info_.fps < 0) info_.fps = 0;
  const double declared = capture_->get(cv::CAP_PROP_FRAME_COUNT);
  info_.declared_frames =
      std::isfinite(declared) && declared > 0 ? std::llround(declared) : 0;
  if (!Decode(&first_)) {
    throw InputError(not_a_video + " (no frame decodes)");
  }
  info_.width = first_.image.cols;
  info_.height = first_.image.rows;
}

VideoReader::~VideoReader() = default;

bool VideoReader::Read(VideoFrame* frame) {
  if (first_pending_) {
    first_pending_ = false;
    *frame = std::move(first_);
    return true;
  }
  return Decode(frame);
}

bool VideoReader::Decode(VideoFrame* frame) {
  cv::Mat image;
  if (!capture_->read(image) || image.empty()) return false;
  if (image.depth() != CV_8U) return false;
  // FFmpeg converts to BGR; grey or BGRA would be another backend's habit.
  if (image.channels() == 1) cv::cvtColor(image, image, cv::COLOR_GRAY2BGR);
  if (image.channels() == 4) cv::cvtColor(image, image, cv::COLOR_BGRA2BGR);
  frame->index = next_index_++;
  // The stamp of the frame just decoded; containers without one (or with
  // stamps that go backwards) get index / fps, or the previous stamp plus
  // one 30 fps step.
  double t = capture_->get(cv::CAP_PROP_POS_MSEC) / 1000.0;
  if (!std::isfinite(t) || t < 0 || t <= last_time_s_) {
    t = info_.fps > 0 ? frame->index / info_.fps : last_time_s_ + 1.0 / 30;
    t = std::max(t, last_time_s_ + 1e-6);
  }
  last_time_s_ = t;
  frame->time_s = t;
  frame->image = std::move(image);
  return true;
}

bool HasVideoExtension(const std::string& path) {
  static const char* const kExtensions[] = {
      ".mp4",  ".mov", ".avi", ".mkv", ".webm", ".m4v", ".mpg",
      ".mpeg", ".wmv", ".flv", ".3gp", ".ts",   ".mts"};
  const std::string ext =
      Lower(std::filesystem::path(path).extension().string());
  return std::find(std::begin(kExtensions), std::end(kExtensions), ext) !=
         std::end(kExtensions);
}

}  // namespace vantage
