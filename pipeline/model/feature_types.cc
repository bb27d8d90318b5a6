#include "pipeline/model/feature_types.h"

#include <utility>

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

const char* ToString(PairRejection rejection) {
  switch (rejection) {
    case PairRejection::kNone:
      return "none";
    case PairRejection::kTooFewMatches:
      return "too_few_matches";
    case PairRejection::kTooFewInliers:
      return "too_few_inliers";
    case PairRejection::kUndeterminedPose:
      return "undetermined_pose";
    case PairRejection::kChanceInliers:
      return "chance_inliers";
  }
  return "unknown";
}

std::string RiskNames(uint32_t risks) {
  static constexpr std::pair<uint32_t, const char*> kNames[] = {
      {kRiskUncertainPose, "uncertain_pose"},
      {kRiskWideViewpoint, "wide_viewpoint"},
      {kRiskCalibrationMismatch, "calibration_mismatch"},
      {kRiskChained, "chained"},
  };
  std::string out;
  for (const auto& [bit, name] : kNames) {
    if ((risks & bit) == 0) continue;
    if (!out.empty()) out += "+";
    out += name;
  }
  return out.empty() ? "none" : out;
}

}  // namespace vantage
