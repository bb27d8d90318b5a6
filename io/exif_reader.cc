#include "io/exif_reader.h"

#include <mutex>
#include <string>

// exiv2 0.27's headers use std::auto_ptr, deprecated since C++11.
#pragma GCC diagnostic push
#pragma GCC diagnostic ignored "-Wdeprecated-declarations"
#include <exiv2/exiv2.hpp>

namespace vantage {
namespace {

void LockXmp(void* mutex, bool lock) {
  auto* m = static_cast<std::mutex*>(mutex);
  lock ? m->lock() : m->unlock();
}

// Once per process, before any thread parses: the XMP toolkit's own setup
// is not thread-safe (exiv2's xmp_exiv2.hpp), and exiv2's warnings about
// odd maker notes would otherwise go to stderr; a problem with the EXIF is
// never an error here, only "no EXIF".
void InitializeExiv2() {
  static std::once_flag once;
  std::call_once(once, [] {
    static std::mutex xmp_mutex;
    Exiv2::XmpParser::initialize(LockXmp, &xmp_mutex);
    Exiv2::LogMsg::setLevel(Exiv2::LogMsg::mute);
  });
}

std::string Trim(const std::string& text) {
  const char* space = " \t\r\n\v\f";
  const size_t begin = text.find_first_not_of(space);
  if (begin == std::string::npos) return "";
  return text.substr(begin, text.find_last_not_of(space) - begin + 1);
}

// The value of `key` if present, else nullptr.
const Exiv2::Exifdatum* Find(const Exiv2::ExifData& exif, const char* key) {
  const auto it = exif.findKey(Exiv2::ExifKey(key));
  return it == exif.end() || it->count() == 0 ? nullptr : &*it;
}

ExifInfo FromImage(Exiv2::Image& image) {
  image.readMetadata();
  const Exiv2::ExifData& exif = image.exifData();
  ExifInfo info;
  info.present = !exif.empty();
  if (const auto* make = Find(exif, "Exif.Image.Make")) {
    // AsciiValue keeps padding NULs some cameras write; cut at the first.
    info.make = Trim(make->toString().c_str());
  }
  if (const auto* model = Find(exif, "Exif.Image.Model")) {
    info.model = Trim(model->toString().c_str());
  }
  if (const auto* focal = Find(exif, "Exif.Photo.FocalLength")) {
    // As a rational in double precision (toFloat() would round 5.85).
    const Exiv2::Rational mm = focal->toRational();
    if (mm.first > 0 && mm.second > 0) {
      info.focal_length_mm = static_cast<double>(mm.first) / mm.second;
    }
  }
  if (const auto* focal = Find(exif, "Exif.Photo.FocalLengthIn35mmFilm")) {
    const double mm = static_cast<double>(focal->toLong());
    if (mm > 0) info.focal_length_35mm = mm;
  }
  info.header_width = image.pixelWidth();
  info.header_height = image.pixelHeight();
  if (const auto* orientation = Find(exif, "Exif.Image.Orientation")) {
    const long value = orientation->toLong();
    if (value >= 1 && value <= 8) info.orientation = static_cast<int>(value);
  }
  return info;
}

}  // namespace

ExifInfo ReadExif(const std::string& path) {
  InitializeExiv2();
  try {
    auto image = Exiv2::ImageFactory::open(path);
    if (image.get() == nullptr) return ExifInfo();
    return FromImage(*image);
  } catch (...) {  // Exiv2::AnyError, std::bad_alloc: "no EXIF", as promised
    return ExifInfo();
  }
}

ExifInfo ReadExifFromMemory(const uint8_t* data, size_t size) {
  InitializeExiv2();
  try {
    auto image = Exiv2::ImageFactory::open(
        static_cast<const Exiv2::byte*>(data), static_cast<long>(size));
    if (image.get() == nullptr) return ExifInfo();
    return FromImage(*image);
  } catch (...) {
    return ExifInfo();
  }
}

}  // namespace vantage

#pragma GCC diagnostic pop
