#include "io/images/image_mask.h"
#include <openssl/evp.h>

#include <cerrno>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <opencv2/imgcodecs.hpp>
#include <opencv2/imgproc.hpp>
#include <stdexcept>

#include "io/images/image_file_check.h"
#include "io/images/image_reader.h"
#include "pipeline/base/error.h"

namespace vantage {
namespace {

namespace fs = std::filesystem;

[[noreturn]] void Fail(const std::string& path, const std::string& problem) {
  throw InputError(path + ": " + problem);
}

std::string SizeText(int width, int height) {
  return std::to_string(width) + "x" + std::to_string(height) + " px";
}

}  // namespace

std::string MaskPathFor(const std::string& mask_dir,
                        const std::string& image_name) {
  return (fs::path(mask_dir) / (image_name + ".png")).string();
}

std::string Sha256Hex(const std::vector<uint8_t>& bytes) {
  unsigned char digest[EVP_MAX_MD_SIZE];
  unsigned int length = 0;
  if (EVP_Digest(bytes.data(), bytes.size(), digest, &length, EVP_sha256(),
                 nullptr) != 1) {
    throw std::runtime_error("OpenSSL's SHA-256 failed");
  }
  static const char kHex[] = "0123456789abcdef";
  std::string hex;
  for (unsigned int i = 0; i < length; ++i) {
    hex += kHex[digest[i] >> 4];
    hex += kHex[digest[i] & 15];
  }
  return hex;
}

cv::Mat DecodeImageMask(const std::string& path,
                        const std::vector<uint8_t>& bytes, int width,
                        int height, const std::string& image_name) {
  // The same structural checks as for photos: OpenCV decodes a truncated
  // PNG into a partly blank mask without a word.
  try {
    CheckImageFile(path, bytes);
  } catch (const InputError& e) {
    std::string reason = e.what();
    if (reason.rfind(path + ": ", 0) == 0) reason.erase(0, path.size() + 2);
    Fail(path, "not a readable mask: " + reason);
  }
  cv::Mat grey;
  try {
    // ANYDEPTH keeps a 16-bit mask's low values from rounding to zero.
    grey = cv::imdecode(bytes, cv::IMREAD_GRAYSCALE | cv::IMREAD_ANYDEPTH);
  } catch (const cv::Exception& e) {
    Fail(path,
         "not a readable mask: corrupt or unsupported image data "
         "(OpenCV: " +
             e.err + ")");
  }
  if (grey.empty()) {
    Fail(path, "not a readable mask: corrupt or unsupported image data");
  }
  if (grey.cols != width || grey.rows != height) {
    Fail(path, "the mask is " + SizeText(grey.cols, grey.rows) +
                   " but its image " + image_name + " is " +
                   SizeText(width, height));
  }
  cv::Mat keep;
  cv::compare(grey, 0, keep, cv::CMP_NE);  // 255 where nonzero
  return keep;
}

cv::Mat ReadImageMask(const std::string& path, int width, int height,
                      const std::string& image_name) {
  return DecodeImageMask(path, ReadWholeFile(path, "a mask"), width, height,
                         image_name);
}

double MaskedShare(const cv::Mat& keep) {
  if (keep.empty()) return 0;
  const double total = static_cast<double>(keep.total());
  return (total - cv::countNonZero(keep)) / total;
}

}  // namespace vantage
