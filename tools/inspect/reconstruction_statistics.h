// The numbers that say how far to trust a reconstruction, recomputed from
// the model itself (observations, reprojection errors, track lengths), plus
// the per-image pose uncertainty of our report.json when there is one, and
// the images that stand out from the rest, each with the reason.
#pragma once

#include <nlohmann/json.hpp>
#include <optional>
#include <string>
#include <utility>
#include <vector>

#include "pipeline/model/reconstruction.h"
#include "tools/render/histogram_plot.h"

namespace vantage {

struct ReconstructionStatisticsOptions {
  // An image stands out when its mean reprojection error exceeds
  // error_ratio times the median over the images (and min_error_px), its
  // position or rotation standard deviation exceeds uncertainty_ratio times
  // the median, or it has fewer than few_observations_ratio times the
  // median number of observations.
  double error_ratio = 3.0;
  double min_error_px = 0.5;
  double uncertainty_ratio = 3.0;
  double few_observations_ratio = 1.0 / 3.0;
  // Reprojection-error histogram: `error_bins` bins, the last holding
  // everything above; the width is the smallest of 0.02, 0.05, 0.1, 0.25,
  // 0.5, 1, 2, 5 px whose bins reach the 99th percentile.
  int error_bins = 24;
};

struct ImageStatistics {
  std::string name;
  ImageId image_id = 0;
  size_t observations = 0;  // features linked to a point in front of it
  double mean_error_px = 0;
  std::optional<double> position_std;      // from report.json
  std::optional<double> rotation_std_deg;  // from report.json
  std::vector<std::string> stands_out;     // why, empty if it does not
};

struct ReconstructionStatistics {
  size_t cameras = 0;
  size_t images = 0;  // in the model
  size_t registered_images = 0;
  size_t points = 0;
  size_t observations = 0;   // with a reprojection residual
  size_t behind_camera = 0;  // linked, but behind the camera: no residual
  double mean_track_length = 0;
  double mean_error_px = 0;
  double median_error_px = 0;
  // COLMAP's "Mean reprojection error": the mean over points of each
  // point's mean error (Reconstruction::MeanPointReprojectionError).
  double mean_point_error_px = 0;
  double median_image_error_px = 0;  // median of the per-image means
  size_t median_image_observations = 0;
  std::optional<double> median_position_std;
  std::optional<double> median_rotation_std_deg;
  std::vector<ImageStatistics> per_image;  // registered images, by name
  // From report.json: images that were not registered, and why.
  std::vector<std::pair<std::string, std::string>> not_registered;
  Histogram track_length;        // counts add up to `points`
  Histogram reprojection_error;  // counts add up to `observations`
};

// `report` is our report.json (nullptr if none); its first model's images
// give the pose standard deviations, matched by name.
ReconstructionStatistics ComputeReconstructionStatistics(
    const Reconstruction& model, const nlohmann::json* report,
    const ReconstructionStatisticsOptions& options);

}  // namespace vantage
