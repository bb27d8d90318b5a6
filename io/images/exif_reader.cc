#include "io/images/exif_reader.h"

#include <cstdio>
#include <ctime>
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

// Degrees from EXIF's three rationals (degrees, minutes, seconds) and its
// N/S or E/W reference; false if malformed.
bool ReadGpsAngle(const Exiv2::ExifData& exif, const char* key,
                  const char* ref_key, char negative_ref, double* degrees) {
  const auto* value = Find(exif, key);
  if (value == nullptr || value->count() != 3) return false;
  double parts[3];
  for (long i = 0; i < 3; ++i) {
    const Exiv2::Rational r = value->toRational(i);
    if (r.second <= 0 || r.first < 0) return false;
    parts[i] = static_cast<double>(r.first) / r.second;
  }
  *degrees = parts[0] + parts[1] / 60 + parts[2] / 3600;
  const auto* ref = Find(exif, ref_key);
  if (ref != nullptr && !ref->toString().empty() &&
      ref->toString()[0] == negative_ref) {
    *degrees = -*degrees;
  }
  return true;
}

void ReadGps(const Exiv2::ExifData& exif, ExifInfo* info) {
  double latitude = 0, longitude = 0;
  if (!ReadGpsAngle(exif, "Exif.GPSInfo.GPSLatitude",
                    "Exif.GPSInfo.GPSLatitudeRef", 'S', &latitude) ||
      !ReadGpsAngle(exif, "Exif.GPSInfo.GPSLongitude",
                    "Exif.GPSInfo.GPSLongitudeRef", 'W', &longitude) ||
      latitude > 90 || longitude > 180 || latitude < -90 || longitude < -180) {
    return;
  }
  info->has_gps = true;
  info->gps_latitude_deg = latitude;
  info->gps_longitude_deg = longitude;
  if (const auto* altitude = Find(exif, "Exif.GPSInfo.GPSAltitude")) {
    const Exiv2::Rational r = altitude->toRational();
    if (r.second > 0) {
      info->has_gps_altitude = true;
      info->gps_altitude_m = static_cast<double>(r.first) / r.second;
      // Reference 1: below sea level.
      if (const auto* ref = Find(exif, "Exif.GPSInfo.GPSAltitudeRef")) {
        if (ref->toLong() == 1) info->gps_altitude_m = -info->gps_altitude_m;
      }
    }
  }
}

// "YYYY:MM:DD HH:MM:SS" as seconds since 1970 (read as UTC).
void ReadCaptureTime(const Exiv2::ExifData& exif, ExifInfo* info) {
  const auto* value = Find(exif, "Exif.Photo.DateTimeOriginal");
  if (value == nullptr) return;
  std::tm tm{};
  const std::string text = value->toString();
  if (std::sscanf(text.c_str(), "%d:%d:%d %d:%d:%d", &tm.tm_year, &tm.tm_mon,
                  &tm.tm_mday, &tm.tm_hour, &tm.tm_min, &tm.tm_sec) != 6 ||
      tm.tm_year < 1900 || tm.tm_mon < 1 || tm.tm_mon > 12 || tm.tm_mday < 1 ||
      tm.tm_mday > 31 || tm.tm_hour > 23 || tm.tm_min > 59 || tm.tm_sec > 60) {
    return;  // blank ("    :  :     :  :  ") or malformed
  }
  tm.tm_year -= 1900;
  tm.tm_mon -= 1;
  info->has_capture_time = true;
  info->capture_time_s = static_cast<double>(timegm(&tm));
  if (const auto* sub = Find(exif, "Exif.Photo.SubSecTimeOriginal")) {
    // Digits of a decimal fraction: "25" is 0.25 s.
    const std::string digits = Trim(sub->toString().c_str());
    if (!digits.empty() && digits.size() < 10 &&
        digits.find_first_not_of("0123456789") == std::string::npos) {
      info->capture_time_s += std::stod("0." + digits);
    }
  }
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
  ReadGps(exif, &info);
  ReadCaptureTime(exif, &info);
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
