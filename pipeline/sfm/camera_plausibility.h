// Whether the intrinsics an adjustment refined still describe a physical
// camera. An image that is its own camera (an internet photo, a crop) and
// sees few points lets focal length, distortion and depth trade against
// each other: the adjustment can reach a small reprojection error with a
// focal length many times its prior or a distortion that folds the image.
// Such an image is taken out of the model (COLMAP's mapper does the same
// with its focal-ratio and extra-parameter bounds), with the reason.
#pragma once

#include <string>

#include "pipeline/model/types.h"

namespace vantage {

struct CameraPlausibility {
  // The refined focal length over its prior (EXIF, the focal check or the
  // guess of 1.2 x the longest side) must stay within this factor either
  // way: a zoom or a crop of a photo changes it by a few times, not ten.
  // COLMAP bounds the focal length over the longest side to [0.1, 10]
  // (Camera::HasBogusParams); without EXIF the prior is 1.2 x that side,
  // so the two bounds nearly agree.
  double max_focal_ratio = 10;
  // The radial distortion's magnification against the centre,
  // d r_distorted / d r = 1 + 3 k1 r^2 + 5 k2 r^4 in focal units
  // (unitless: the same at any resolution), must stay within this factor
  // either way everywhere from the centre out to the ray that lands on the
  // farthest image corner, and some ray must land there: a rectilinear
  // lens stretches or squeezes its corners by tens of percent, and a
  // magnification falling to zero is where the image folds back on itself.
  double max_corner_magnification = 3;
};

// Empty if `refined` is plausible given its prior focal length (pixels),
// else why not, in one line.
std::string ImplausibleIntrinsics(const Camera& refined, double prior_focal_px,
                                  const CameraPlausibility& limits = {});

}  // namespace vantage
