#include "features/feature_types.h"

namespace vantage {

bool IsVerified(TwoViewGeometryType type) {
  return type == TwoViewGeometryType::kCalibrated ||
         type == TwoViewGeometryType::kUncalibrated ||
         type == TwoViewGeometryType::kPlanar ||
         type == TwoViewGeometryType::kPanoramic;
}

const char* ToString(TwoViewGeometryType type) {
  switch (type) {
    case TwoViewGeometryType::kUndefined:
      return "undefined";
    case TwoViewGeometryType::kDegenerate:
      return "degenerate";
    case TwoViewGeometryType::kCalibrated:
      return "calibrated";
    case TwoViewGeometryType::kUncalibrated:
      return "uncalibrated";
    case TwoViewGeometryType::kPlanar:
      return "planar";
    case TwoViewGeometryType::kPanoramic:
      return "panoramic";
  }
  return "unknown";
}

}  // namespace vantage
