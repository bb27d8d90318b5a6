#include "io/video/frame_writer.h"

#include <cstdio>
#include <opencv2/imgcodecs.hpp>
#include <string_view>
#include <vector>

#include "io/files/atomic_write.h"
#include "pipeline/base/error.h"

namespace vantage {

std::string FrameFileName(int64_t index) {
  char name[32];
  std::snprintf(name, sizeof name, "frame-%06lld.png",
                static_cast<long long>(index));
  return name;
}

void WriteFramePng(const cv::Mat& image, const std::string& path) {
  std::vector<uchar> png;
  // Level 1: PNG is lossless at any level; higher levels cost several
  // times the CPU for files ~10% smaller.
  if (!cv::imencode(".png", image, png, {cv::IMWRITE_PNG_COMPRESSION, 1})) {
    throw IoError(path + ": cannot encode the frame as PNG");
  }
  WriteFileAtomically(
      path,
      std::string_view(reinterpret_cast<const char*>(png.data()), png.size()));
}

}  // namespace vantage
