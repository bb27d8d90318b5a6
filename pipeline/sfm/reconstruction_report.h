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
};

ModelStatistics ComputeModelStatistics(const Reconstruction& reconstruction);

// One model as JSON: statistics, per-image entries (name, observations,
// mean error, position and rotation standard deviations), cameras with
// their prior and refined parameters.
nlohmann::json ModelToJson(const MapperModel& model, const MapperInput& input);

}  // namespace vantage
