#include "io/images/image_reader.h"

#include <algorithm>
#include <cctype>
#include <cerrno>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <opencv2/imgcodecs.hpp>
#include <opencv2/imgproc.hpp>
#include <system_error>

#include "io/images/exif_reader.h"
#include "io/images/image_file_check.h"
#include "pipeline/base/error.h"

namespace vantage {
namespace {

namespace fs = std::filesystem;

[[noreturn]] void Fail(const std::string& path, const std::string& problem) {
  throw InputError(path + ": " + problem);
}

bool HasImageSuffix(const fs::path& file) {
  std::string ext = file.extension().string();
  std::transform(ext.begin(), ext.end(), ext.begin(),
                 [](unsigned char c) { return std::tolower(c); });
  return ext == ".jpg" || ext == ".jpeg" || ext == ".png" || ext == ".tif" ||
         ext == ".tiff";
}

// OpenCV's decoders give 8 or 16 bit with 1-4 channels for what the reader
// lets through; the pipeline wants 8-bit grey or BGR.
cv::Mat ToEightBitGreyOrBgr(const std::string& path, cv::Mat image) {
  if (image.depth() == CV_16U) {
    image.convertTo(image, CV_8U, 255.0 / 65535.0);  // 65535 -> 255, rounded
  } else if (image.depth() != CV_8U) {
    Fail(path, "unsupported pixel type (only 8- and 16-bit integer images)");
  }
  switch (image.channels()) {
    case 1:
    case 3:
      return image;
    case 2: {  // grey + alpha
      cv::Mat grey;
      cv::extractChannel(image, grey, 0);
      return grey;
    }
    case 4: {
      cv::Mat bgr;
      cv::cvtColor(image, bgr, cv::COLOR_BGRA2BGR);
      return bgr;
    }
    default:
      Fail(path, "unsupported number of channels (" +
                     std::to_string(image.channels()) + ")");
  }
}

}  // namespace

std::vector<uint8_t> ReadWholeFile(const std::string& path,
                                   const std::string& what) {
  std::error_code error;
  if (fs::is_directory(path, error)) Fail(path, "is a folder, not " + what);
  std::ifstream in(path, std::ios::binary | std::ios::ate);
  if (!in) Fail(path, std::string("cannot open: ") + std::strerror(errno));
  const std::streamoff size = in.tellg();
  std::vector<uint8_t> bytes(size > 0 ? static_cast<size_t>(size) : 0);
  in.seekg(0);
  if (!bytes.empty() && !in.read(reinterpret_cast<char*>(bytes.data()),
                                 static_cast<std::streamsize>(bytes.size()))) {
    Fail(path, "cannot read the whole file");
  }
  return bytes;
}

namespace {

// A folder Vantage wrote (an output folder or a workspace) or a hidden
// one: its images (preview.png, checkpoints) are not photos of the scene.
bool SkipFolder(const fs::path& dir) {
  const std::string name = dir.filename().string();
  if (!name.empty() && name[0] == '.') return true;
  std::error_code error;
  return fs::exists(dir / "database.db", error) ||
         (fs::exists(dir / "report.json", error) &&
          fs::exists(dir / "sparse", error));
}

}  // namespace

bool HasImageFileSuffix(const std::string& path) {
  return HasImageSuffix(fs::path(path));
}

std::vector<std::string> ListImageFiles(const std::string& dir) {
  std::error_code error;
  if (!fs::is_directory(dir, error)) {
    Fail(dir, error ? "cannot read folder: " + error.message()
                    : std::string("not a folder"));
  }
  std::vector<std::string> names;
  // Subfolders too (shoots kept in folders of their own); links to
  // folders are not followed, so a loop of links cannot trap the walk.
  fs::recursive_directory_iterator it(
      dir, fs::directory_options::skip_permission_denied, error);
  for (; !error && it != fs::recursive_directory_iterator();
       it.increment(error)) {
    std::error_code type_error;  // a dangling link is skipped, not fatal
    if (it->is_directory(type_error)) {
      if (SkipFolder(it->path())) it.disable_recursion_pending();
      continue;
    }
    if (it->is_regular_file(type_error) && HasImageSuffix(it->path())) {
      names.push_back(ImageNameInFolder(dir, it->path().string()));
    }
  }
  if (error) Fail(dir, "cannot read folder: " + error.message());
  std::sort(names.begin(), names.end());  // byte order: the same everywhere
  std::vector<std::string> paths;
  paths.reserve(names.size());
  for (const std::string& name : names) {
    paths.push_back((fs::path(dir) / name).string());
  }
  return paths;
}

std::string ImageNameInFolder(const std::string& dir, const std::string& path) {
  std::error_code error;
  const fs::path relative = fs::path(path).lexically_relative(dir);
  if (relative.empty() || *relative.begin() == "..") {
    return fs::path(path).filename().generic_string();
  }
  return relative.generic_string();
}

cv::Mat ReadImage(const std::string& path, ImageInfo* info) {
  const std::vector<uint8_t> bytes = ReadWholeFile(path, "an image");
  CheckImageFile(path, bytes);
  cv::Mat decoded;
  try {
    // IMREAD_UNCHANGED keeps 16 bit and, unlike the other flags, never
    // applies the EXIF orientation: images are used as stored.
    decoded = cv::imdecode(bytes, cv::IMREAD_UNCHANGED);
  } catch (const cv::Exception& e) {
    Fail(path, "corrupt or unsupported image data (OpenCV: " + e.err + ")");
  }
  if (decoded.empty()) Fail(path, "corrupt or unsupported image data");
  const int bit_depth = decoded.depth() == CV_16U ? 16 : 8;
  cv::Mat image = ToEightBitGreyOrBgr(path, std::move(decoded));
  if (info != nullptr) {
    info->path = path;
    info->name = fs::path(path).filename().string();
    info->width = image.cols;
    info->height = image.rows;
    info->channels = image.channels();
    info->bit_depth = bit_depth;
    info->exif = ReadExifFromMemory(bytes.data(), bytes.size());
  }
  return image;
}

}  // namespace vantage
