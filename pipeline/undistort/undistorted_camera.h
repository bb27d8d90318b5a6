// The PINHOLE camera that an undistorted image is drawn with, chosen by
// the rule of COLMAP 3.8's image_undistorter (UndistortCamera), so that
// dense MVS, splatting trainers and COLMAP itself see the same cameras
// whichever of the two programs undistorted the images:
//
//   - the focal length(s) and principal point are kept;
//   - the image borders are undistorted, and the image size is scaled
//     (the principal point with it) so that the new frame holds only valid
//     pixels (blank_pixels 0), every source pixel (blank_pixels 1), or in
//     between; each axis is scaled on its own, by a factor clamped to
//     [min_scale, max_scale];
//   - a camera without distortion keeps its size;
//   - last, the whole camera is scaled down so that its longer side is at
//     most max_image_size.
#pragma once

#include <string>

#include "pipeline/model/types.h"

namespace vantage {

struct UndistortOptions {
  // 0: crop to the pixels that have a source (no blank border); 1: keep
  // every source pixel (a blank border where distortion pulls the frame
  // in). COLMAP's --blank_pixels; its default is 0.
  double blank_pixels = 0;
  // Limits of the per-axis size factor (COLMAP's defaults).
  double min_scale = 0.2;
  double max_scale = 2.0;
  // Longest side of the undistorted images, px; 0 for no limit.
  int max_image_size = 0;

  // "" when valid, else what is wrong, naming the option.
  std::string Check() const;
};

// True when the camera has no distortion to remove: PINHOLE, or radial
// terms all below 1e-8 (COLMAP's Camera::IsUndistorted).
bool IsUndistorted(const Camera& camera);

// The PINHOLE camera of the undistorted image of `camera` (same camera_id).
// Throws InputError for a BAL camera or one with no image size.
Camera UndistortedCamera(const Camera& camera, const UndistortOptions& options);

// `pinhole` (PINHOLE) for an image resized to width x height: each axis's
// focal length and principal point scaled by that axis's factor.
Camera ResizedPinhole(const Camera& pinhole, int width, int height);

}  // namespace vantage
