#include "tools/render/png_file.h"

#include <opencv2/imgcodecs.hpp>
#include <string_view>
#include <vector>

#include "io/files/atomic_write.h"
#include "pipeline/base/error.h"

namespace vantage {

void WritePngAtomically(const cv::Mat& picture, const std::string& path) {
  std::vector<uchar> bytes;
  // Level 6 of 9: within a few per cent of the smallest file, much faster.
  if (picture.empty() ||
      !cv::imencode(".png", picture, bytes, {cv::IMWRITE_PNG_COMPRESSION, 6})) {
    throw InputError(path + ": cannot encode the picture as PNG");
  }
  WriteFileAtomically(
      path, std::string_view(reinterpret_cast<const char*>(bytes.data()),
                             bytes.size()));
}

}  // namespace vantage
