#include "pipeline/sfm/camera_plausibility.h"

#include <cmath>
#include <cstdio>

#include "pipeline/model/camera_model.h"

namespace vantage {

std::string ImplausibleIntrinsics(const Camera& refined, double prior_focal_px,
                                  const CameraPlausibility& limits) {
  const double focal = MeanFocalLength(refined.model, refined.params.data());
  char text[240];
  if (prior_focal_px > 0) {
    const double ratio = focal / prior_focal_px;
    if (!(ratio <= limits.max_focal_ratio &&
          ratio >= 1 / limits.max_focal_ratio)) {
      std::snprintf(text, sizeof text,
                    "its camera's focal length went to %.0f px, %.3gx its "
                    "prior %.0f px (beyond %gx either way)",
                    focal, ratio, prior_focal_px, limits.max_focal_ratio);
      return text;
    }
  }
  double k1 = 0, k2 = 0;
  switch (refined.model) {
    case CameraModelId::kSimpleRadial:
      k1 = refined.params[3];
      break;
    case CameraModelId::kRadial:
      k1 = refined.params[3];
      k2 = refined.params[4];
      break;
    case CameraModelId::kBal:
      k1 = refined.params[1];
      k2 = refined.params[2];
      break;
    case CameraModelId::kPinhole:
      return "";
  }
  if (!(focal > 0) || refined.width <= 0 || refined.height <= 0) return "";
  const double r2 =
      (std::pow(0.5 * refined.width, 2) + std::pow(0.5 * refined.height, 2)) /
      (focal * focal);
  const double magnification = 1 + 3 * k1 * r2 + 5 * k2 * r2 * r2;
  if (!(magnification <= limits.max_corner_magnification &&
        magnification >= 1 / limits.max_corner_magnification)) {
    std::snprintf(text, sizeof text,
                  "its camera's radial distortion (k1 %.3g, k2 %.3g at focal "
                  "%.0f px) magnifies the image corner %.3gx against the "
                  "centre (beyond %gx either way)",
                  k1, k2, focal, magnification,
                  limits.max_corner_magnification);
    return text;
  }
  return "";
}

}  // namespace vantage
