#include "pipeline/stages/camera_prior.h"

#include <algorithm>
#include <cctype>
#include <cmath>
#include <nlohmann/json.hpp>
#include <set>

#include "pipeline/stages/option_text.h"

namespace vantage {
namespace {

struct SensorEntry {
  const char* make;   // lower case, contained in the EXIF make
  const char* model;  // lower case, contained in the EXIF model
  double width_mm;
};

// Sensor widths from the makers' specifications, for cameras whose EXIF
// lacks a 35 mm equivalent. Longest model strings first where one contains
// another.
constexpr SensorEntry kSensors[] = {
    {"kodak", "z612", 5.75},            // 1/2.5", sceaux-castle
    {"kodak", "z650", 5.75},            // 1/2.5"
    {"canon", "powershot s100", 7.44},  // 1/1.7"
    {"canon", "eos 5d mark", 36.0},     // full frame
    {"canon", "eos 550d", 22.3},        // APS-C
    {"nikon", "d800", 35.9},            // full frame
    {"nikon", "d90", 23.6},             // DX
    {"sony", "nex-5n", 23.4},           // APS-C
};

std::string Lower(std::string text) {
  std::transform(text.begin(), text.end(), text.begin(),
                 [](unsigned char c) { return std::tolower(c); });
  return text;
}

}  // namespace

std::string CameraOptions::Check() const {
  if (intrinsics) {
    const auto& k = *intrinsics;
    if (!(k[0] > 0) || !(k[1] > 0)) {
      return "--intrinsics: focal lengths fx, fy must be positive";
    }
    for (double v : k) {
      if (!std::isfinite(v)) return "--intrinsics: values must be finite";
    }
    if (model != CameraModelId::kPinhole) {
      return "--intrinsics gives a PINHOLE camera; --camera-model " +
             std::string(ModelInfo(model).name) + " conflicts with it";
    }
  }
  if (model == CameraModelId::kBal) {
    return "--camera-model must be PINHOLE, SIMPLE_RADIAL or RADIAL";
  }
  return "";
}

std::optional<double> SensorWidthMm(const std::string& make,
                                    const std::string& model) {
  const std::string make_lower = Lower(make);
  const std::string model_lower = Lower(model);
  for (const SensorEntry& entry : kSensors) {
    if (make_lower.find(entry.make) != std::string::npos &&
        model_lower.find(entry.model) != std::string::npos) {
      return entry.width_mm;
    }
  }
  return std::nullopt;
}

FocalPrior FocalFromExif(const ExifInfo& exif, int width, int height) {
  const double size = std::max(width, height);
  // A sensor we know beats the 35 mm equivalent, which firmware rounds to
  // a nominal value: on sceaux-castle (Kodak Z612, 35 mm "equivalent") the
  // table lands 0.9% from the calibrated focal length, f35 / 36 5.3%.
  if (exif.focal_length_mm > 0) {
    if (const auto sensor = SensorWidthMm(exif.make, exif.model)) {
      return {exif.focal_length_mm / *sensor * size, true, "exif-sensor-table"};
    }
  }
  if (exif.focal_length_35mm > 0) {
    return {exif.focal_length_35mm / 36.0 * size, true, "exif-35mm"};
  }
  // About a 45 degree field of view across the longest side: COLMAP's
  // default guess, refined by the mapper.
  return {1.2 * size, false, "guess"};
}

bool ExiflessImagesPerImage(const std::vector<ExifInfo>& exif) {
  std::set<std::pair<int, int>> sizes;
  for (const ExifInfo& e : exif) {
    if (e.NamesCamera()) return true;
    sizes.emplace(e.header_width, e.header_height);
  }
  return sizes.size() > 1;
}

std::string CameraGroupingKey(const CameraOptions& options,
                              const ImageInfo& image) {
  if (options.intrinsics) return kGivenIntrinsicsKey;
  if (options.single_camera) return "single";
  if (options.exifless_per_image && !image.exif.NamesCamera()) {
    // Nothing says which camera took it: sharing intrinsics by image size
    // alone would be a guess, so it gets a camera of its own
    // (--single-camera forces one).
    return "image|" + image.name + "|" + std::to_string(image.width) + "x" +
           std::to_string(image.height);
  }
  return image.exif.make + "|" + image.exif.model + "|" +
         OptionText(image.exif.focal_length_mm) + "|" +
         OptionText(image.exif.focal_length_35mm) + "|" +
         std::to_string(image.width) + "x" + std::to_string(image.height);
}

std::string WhyCannotShareCamera(const WorkspaceCamera& existing, int width,
                                 int height) {
  if (existing.camera.width == width && existing.camera.height == height) {
    return "";
  }
  return std::to_string(width) + "x" + std::to_string(height) +
         ", but the one camera (" +
         (existing.grouping_key == kGivenIntrinsicsKey ? "--intrinsics"
                                                       : "--single-camera") +
         ") is " + std::to_string(existing.camera.width) + "x" +
         std::to_string(existing.camera.height) + ", from the first image";
}

WorkspaceCamera MakeCamera(const CameraOptions& options, const ImageInfo& image,
                           CameraId camera_id) {
  WorkspaceCamera c;
  c.camera.camera_id = camera_id;
  c.camera.width = image.width;
  c.camera.height = image.height;
  c.grouping_key = CameraGroupingKey(options, image);
  if (options.intrinsics) {
    const auto& k = *options.intrinsics;
    c.camera.model = CameraModelId::kPinhole;
    c.camera.params = {k[0], k[1], k[2], k[3]};
    c.prior_focal_length = true;
    return c;
  }
  const FocalPrior focal = FocalFromExif(image.exif, image.width, image.height);
  const double cx = image.width / 2.0;
  const double cy = image.height / 2.0;
  c.camera.model = options.model;
  c.prior_focal_length = focal.known;
  switch (options.model) {
    case CameraModelId::kPinhole:
      c.camera.params = {focal.focal_px, focal.focal_px, cx, cy};
      break;
    case CameraModelId::kRadial:
      c.camera.params = {focal.focal_px, cx, cy, 0, 0};
      break;
    default:  // SIMPLE_RADIAL; Check() rejects BAL
      c.camera.params = {focal.focal_px, cx, cy, 0};
      break;
  }
  return c;
}

std::string ExifToJson(const ExifInfo& exif) {
  nlohmann::json j{{"present", exif.present},
                   {"make", exif.make},
                   {"model", exif.model},
                   {"focal_length_mm", exif.focal_length_mm},
                   {"focal_length_35mm", exif.focal_length_35mm},
                   {"orientation", exif.orientation}};
  // Where and when, for pair selection (pipeline/stages/pair_candidates.h).
  if (exif.has_gps) {
    j["gps_latitude_deg"] = exif.gps_latitude_deg;
    j["gps_longitude_deg"] = exif.gps_longitude_deg;
    if (exif.has_gps_altitude) j["gps_altitude_m"] = exif.gps_altitude_m;
  }
  if (exif.has_capture_time) j["capture_time_s"] = exif.capture_time_s;
  return j.dump();
}

}  // namespace vantage
