// Initial cameras at feature time: one PINHOLE camera from given
// intrinsics, or one camera per distinct (EXIF make, model, focal length,
// image size) whose focal length comes from EXIF when it can (checked
// against the pairs after matching, refined by the mapper), or one per
// image when its EXIF says nothing of the camera. Verification uses the
// essential matrix only when the focal length is a prior, not a guess.
#pragma once

#include <array>
#include <optional>
#include <string>
#include <vector>

#include "io/images/image_reader.h"
#include "io/workspace/workspace_database.h"
#include "pipeline/model/camera_model.h"

namespace vantage {

struct CameraOptions {
  // fx, fy, cx, cy: one PINHOLE camera, known, for every image.
  std::optional<std::array<double, 4>> intrinsics;
  // Model of the EXIF-initialised cameras (PINHOLE, SIMPLE_RADIAL, RADIAL).
  CameraModelId model = CameraModelId::kSimpleRadial;
  bool single_camera = false;  // one camera for all images, from the first
  // Images whose EXIF names no camera: one camera each (true), or one per
  // image size (false). Decided per folder by ExiflessImagesPerImage.
  bool exifless_per_image = false;

  std::string Check() const;  // empty if valid, else what is wrong
};

// Sensor width in mm of a camera in our small table (matched on the EXIF
// make and model, case-insensitively); nullopt if it is not there.
std::optional<double> SensorWidthMm(const std::string& make,
                                    const std::string& model);

struct FocalPrior {
  double focal_px = 0;
  bool known = false;  // from EXIF; false for the 1.2 * max(w, h) guess
  std::string source;  // "exif-35mm", "exif-sensor-table", "guess"
};

// focal_mm / sensor width * max(w, h) for a camera in the table; else
// f35 / 36 * max(w, h) with a 35 mm equivalent; else 1.2 * max(w, h).
FocalPrior FocalFromExif(const ExifInfo& exif, int width, int height);

// Whether a folder's images without camera EXIF get a camera each: yes
// when the folder mixes them with photos that have it, or holds them in
// several sizes (internet photos, crops, exports: nothing says they share
// a lens); no when every image lacks it and all have one size (a stripped
// set from one camera: frames of a video, a turntable, a benchmark), which
// then shares one camera per size. `exif` has one entry per image.
bool ExiflessImagesPerImage(const std::vector<ExifInfo>& exif);

// The grouping key of the camera made from --intrinsics: the one camera
// whose calibration is given, not a prior to check against the data.
inline constexpr const char* kGivenIntrinsicsKey = "intrinsics";

// Which images share a camera: kGivenIntrinsicsKey, "single", the EXIF
// fields and the image size joined by '|', or, for an image whose EXIF
// names no camera and no focal length and exifless_per_image,
// "image|NAME|WxH": a camera of its own.
std::string CameraGroupingKey(const CameraOptions& options,
                              const ImageInfo& image);

// The camera `image` gets when its grouping key has none yet.
WorkspaceCamera MakeCamera(const CameraOptions& options, const ImageInfo& image,
                           CameraId camera_id);

// Why an image of `width` x `height` cannot use `existing`, the camera of
// its grouping key: only the one camera of --intrinsics or
// --single-camera (sized by the folder's first image) can differ in size,
// since every other key holds the size. Empty when it can.
std::string WhyCannotShareCamera(const WorkspaceCamera& existing, int width,
                                 int height);

// The EXIF fields as the workspace stores them (a JSON object).
std::string ExifToJson(const ExifInfo& exif);

}  // namespace vantage
