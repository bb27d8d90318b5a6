#include "pipeline/sfm/camera_plausibility.h"

#include <algorithm>
#include <cmath>
#include <cstdio>

#include <Eigen/Core>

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
  double cx = 0, cy = 0;
  switch (refined.model) {
    case CameraModelId::kSimpleRadial:
      cx = refined.params[1];
      cy = refined.params[2];
      k1 = refined.params[3];
      break;
    case CameraModelId::kRadial:
      cx = refined.params[1];
      cy = refined.params[2];
      k1 = refined.params[3];
      k2 = refined.params[4];
      break;
    case CameraModelId::kBal:  // no image size in BAL problems
    case CameraModelId::kPinhole:
      return "";
  }
  if (!(focal > 0) || refined.width <= 0 || refined.height <= 0) return "";
  // The corner farthest from the principal point, its distorted radius
  // r_d in focal units, and the undistorted radius r_u of the ray that
  // lands there: r_d = r_u (1 + k1 r_u^2 + k2 r_u^4).
  const double dx = std::max(cx, refined.width - cx);
  const double dy = std::max(cy, refined.height - cy);
  const double r_d = std::hypot(dx, dy) / focal;
  const Eigen::Vector2d uv = PixelToNormalized(
      refined.model, refined.params.data(), Eigen::Vector2d(cx + dx, cy + dy));
  const double r_u = uv.norm();
  const double u2 = r_u * r_u;
  if (std::abs(r_u * (1 + k1 * u2 + k2 * u2 * u2) - r_d) > 1e-6 * r_d) {
    std::snprintf(text, sizeof text,
                  "its camera's radial distortion (k1 %.3g, k2 %.3g at focal "
                  "%.0f px) folds: no ray reaches the image corner",
                  k1, k2, focal);
    return text;
  }
  // The magnification d r_d / d r_u = 1 + 3 k1 s + 5 k2 s^2 (s = r_u^2)
  // over the image, from the centre to that corner: its extremes lie at
  // the ends or where its derivative in s vanishes.
  auto magnification = [&](double s2) {
    return 1 + 3 * k1 * s2 + 5 * k2 * s2 * s2;
  };
  double low = std::min(1.0, magnification(u2));
  double high = std::max(1.0, magnification(u2));
  if (k2 != 0) {
    const double turn = -3 * k1 / (10 * k2);
    if (turn > 0 && turn < u2) {
      low = std::min(low, magnification(turn));
      high = std::max(high, magnification(turn));
    }
  }
  const double limit = limits.max_corner_magnification;
  if (!(low >= 1 / limit && high <= limit)) {
    std::snprintf(text, sizeof text,
                  "its camera's radial distortion (k1 %.3g, k2 %.3g at focal "
                  "%.0f px) magnifies the image %.3gx to %.3gx against the "
                  "centre (beyond %gx either way)",
                  k1, k2, focal, low, high, limit);
    return text;
  }
  return "";
}

}  // namespace vantage
