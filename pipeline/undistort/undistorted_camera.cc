#include "pipeline/undistort/undistorted_camera.h"

#include <algorithm>
#include <cmath>
#include <limits>

#include "pipeline/base/error.h"

namespace vantage {
namespace {

// COLMAP's Camera::IsUndistorted: a radial term this small moves no pixel
// of any real image by a measurable amount (1e-8 x r^3 at r = 1).
constexpr double kNegligibleDistortion = 1e-8;

Camera PinholeWithSameIntrinsics(const Camera& camera) {
  const CameraModelInfo& info = ModelInfo(camera.model);
  const double* p = camera.params.data();
  const double fx = p[info.focal_indices.front()];
  const double fy = p[info.focal_indices.back()];
  Camera pinhole;
  pinhole.camera_id = camera.camera_id;
  pinhole.model = CameraModelId::kPinhole;
  pinhole.width = camera.width;
  pinhole.height = camera.height;
  pinhole.params = {fx, fy, p[info.principal_point_indices[0]],
                    p[info.principal_point_indices[1]]};
  return pinhole;
}

// The pixel of `pinhole` that sees what `camera` sees at `pixel`.
Eigen::Vector2d ToPinhole(const Camera& camera, const Camera& pinhole,
                          const Eigen::Vector2d& pixel) {
  const Eigen::Vector2d uv =
      PixelToNormalized(camera.model, camera.params.data(), pixel);
  const double* k = pinhole.params.data();
  return {k[0] * uv.x() + k[2], k[1] * uv.y() + k[3]};
}

struct Range {
  double min = std::numeric_limits<double>::max();
  double max = std::numeric_limits<double>::lowest();
  void Add(double v) {
    min = std::min(min, v);
    max = std::max(max, v);
  }
};

// Scales the frame of `pinhole` so that it holds the undistorted image of
// `camera`'s frame as `options.blank_pixels` asks (see the header).
void FitFrameToUndistortedBorder(const Camera& camera,
                                 const UndistortOptions& options,
                                 Camera* pinhole) {
  // Where the centres of the border pixels land, per border.
  Range left, right, top, bottom;
  const double w = camera.width, h = camera.height;
  for (int y = 0; y < camera.height; ++y) {
    left.Add(ToPinhole(camera, *pinhole, {0.5, y + 0.5}).x());
    right.Add(ToPinhole(camera, *pinhole, {w - 0.5, y + 0.5}).x());
  }
  for (int x = 0; x < camera.width; ++x) {
    top.Add(ToPinhole(camera, *pinhole, {x + 0.5, 0.5}).y());
    bottom.Add(ToPinhole(camera, *pinhole, {x + 0.5, h - 0.5}).y());
  }
  const double cx = pinhole->params[2], cy = pinhole->params[3];
  // Factor by which the frame must grow about the principal point to
  // reach a border point, per side; the frame keeps every source pixel at
  // the smallest of them and only valid pixels at the largest.
  const double keep_all_x =
      std::min(cx / (cx - left.min), (w - 0.5 - cx) / (right.max - cx));
  const double keep_all_y =
      std::min(cy / (cy - top.min), (h - 0.5 - cy) / (bottom.max - cy));
  const double valid_only_x =
      std::max(cx / (cx - left.max), (w - 0.5 - cx) / (right.min - cx));
  const double valid_only_y =
      std::max(cy / (cy - top.max), (h - 0.5 - cy) / (bottom.min - cy));
  const double b = options.blank_pixels;
  const double scale_x =
      std::clamp(1 / (keep_all_x * b + valid_only_x * (1 - b)),
                 options.min_scale, options.max_scale);
  const double scale_y =
      std::clamp(1 / (keep_all_y * b + valid_only_y * (1 - b)),
                 options.min_scale, options.max_scale);
  // Truncated, as COLMAP does, so that both programs agree on the size.
  pinhole->width = static_cast<int>(std::max(1.0, scale_x * w));
  pinhole->height = static_cast<int>(std::max(1.0, scale_y * h));
  pinhole->params[2] = cx * pinhole->width / w;
  pinhole->params[3] = cy * pinhole->height / h;
}

}  // namespace

std::string UndistortOptions::Check() const {
  if (!(blank_pixels >= 0 && blank_pixels <= 1)) {
    return "blank_pixels must be in [0, 1]";
  }
  if (!(min_scale > 0 && min_scale <= max_scale && std::isfinite(max_scale))) {
    return "the scale limits must satisfy 0 < min_scale <= max_scale";
  }
  if (max_image_size < 0) return "--max-image-size must be 0 (none) or more";
  return "";
}

bool IsUndistorted(const Camera& camera) {
  for (int i : ModelInfo(camera.model).distortion_indices) {
    if (std::abs(camera.params[i]) > kNegligibleDistortion) return false;
  }
  return true;
}

Camera UndistortedCamera(const Camera& camera,
                         const UndistortOptions& options) {
  if (camera.model == CameraModelId::kBal) {
    throw InputError("camera " + std::to_string(camera.camera_id) +
                     ": BAL cameras have no image to undistort");
  }
  if (camera.width <= 0 || camera.height <= 0) {
    throw InputError("camera " + std::to_string(camera.camera_id) +
                     ": no image size");
  }
  Camera pinhole = PinholeWithSameIntrinsics(camera);
  if (!IsUndistorted(camera)) {
    FitFrameToUndistortedBorder(camera, options, &pinhole);
  }
  if (options.max_image_size > 0) {
    const double scale =
        std::min(static_cast<double>(options.max_image_size) / pinhole.width,
                 static_cast<double>(options.max_image_size) / pinhole.height);
    if (scale < 1) {
      // Rounded, as COLMAP's Camera::Rescale.
      pinhole = ResizedPinhole(
          pinhole, static_cast<int>(std::lround(scale * pinhole.width)),
          static_cast<int>(std::lround(scale * pinhole.height)));
    }
  }
  return pinhole;
}

Camera ResizedPinhole(const Camera& pinhole, int width, int height) {
  const double sx = static_cast<double>(width) / pinhole.width;
  const double sy = static_cast<double>(height) / pinhole.height;
  Camera out = pinhole;
  out.width = width;
  out.height = height;
  out.params = {sx * pinhole.params[0], sy * pinhole.params[1],
                sx * pinhole.params[2], sy * pinhole.params[3]};
  return out;
}

}  // namespace vantage
