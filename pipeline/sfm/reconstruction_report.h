// The numbers that say how far to trust a model, for report.json and the
// closing summary: counts, track lengths, reprojection errors, per-image
// observation counts, errors and pose uncertainty, refined intrinsics.
#pragma once

#include <nlohmann/json.hpp>

#include "pipeline/sfm/incremental_mapper.h"

namespace vantage {

struct ModelStatistics {
  size_t registered_images = 0;
  size_t points = 0;
  size_t observations = 0;
  double mean_track_length = 0;
  double mean_reprojection_px = 0;
  double median_reprojection_px = 0;
  // COLMAP's definition (Reconstruction::MeanPointReprojectionError).
  double mean_point_reprojection_px = 0;
};

ModelStatistics ComputeModelStatistics(const Reconstruction& reconstruction);

// How well the model's relative rotations agree with those verification
// measured for each pair (degrees: count, median, 95th percentile, max),
// over all verified pairs in the model (chained pairs apart, as
// "chained_pairs": kRiskChained) and over the "loop pairs", those
// linking images more than half the folder apart in name order: for a
// walk round an object or a building, the pairs that close the loop. A
// loop that did not close (drift, or a model folded onto itself) shows as
// loop pairs disagreeing by degrees while the rest agree.
nlohmann::json PairRotationAgreement(const Reconstruction& reconstruction,
                                     const MapperInput& input);

// One model as JSON: statistics, per-image entries (name, observations,
// mean error, position and rotation standard deviations), cameras with
// their prior and refined parameters.
nlohmann::json ModelToJson(const MapperModel& model, const MapperInput& input);

}  // namespace vantage
