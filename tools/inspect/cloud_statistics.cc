#include "tools/inspect/cloud_statistics.h"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <stdexcept>

#include "pipeline/base/median.h"
#include "tools/inspect/histogram_builder.h"
#include "tools/inspect/neighbour_search.h"

namespace vantage {
namespace {

void AddExtentAndCentroid(const PointCloud& cloud, CloudStatistics* s) {
  Eigen::Vector3d lo = Eigen::Vector3d::Constant(INFINITY);
  Eigen::Vector3d hi = -lo;
  Eigen::Vector3d sum = Eigen::Vector3d::Zero();
  for (const Eigen::Vector3f& p : cloud.xyz) {
    const Eigen::Vector3d q = p.cast<double>();
    lo = lo.cwiseMin(q);
    hi = hi.cwiseMax(q);
    sum += q;
  }
  // In the file's coordinates: a double-precision cloud is held relative
  // to its offset (io/ply/ply_io.h).
  s->min = lo + cloud.offset;
  s->max = hi + cloud.offset;
  s->size = hi - lo;
  s->diagonal = s->size.norm();
  s->centroid = sum / static_cast<double>(cloud.xyz.size()) + cloud.offset;
  s->has_colour = !cloud.rgb.empty();
  if (s->has_colour) {
    Eigen::Vector3d colour = Eigen::Vector3d::Zero();
    for (const auto& c : cloud.rgb) colour += Eigen::Vector3d(c[0], c[1], c[2]);
    s->mean_colour = colour / static_cast<double>(cloud.rgb.size());
  }
}

// Spacing and outliers from one k-nearest-neighbour pass.
void AddNeighbourStatistics(const NeighbourIndex& index,
                            const CloudStatisticsOptions& options,
                            CloudStatistics* s) {
  const size_t n = index.size();
  const int k = static_cast<int>(
      std::min<size_t>(static_cast<size_t>(options.outlier_k), n - 1));
  s->outlier_k = k;
  s->outlier_std_ratio = options.outlier_std_ratio;
  const std::vector<float> distances =
      index.NeighbourDistances(k, options.threads);
  std::vector<double> nearest(n), score(n);
  for (size_t i = 0; i < n; ++i) {
    const float* row = distances.data() + i * k;
    nearest[i] = row[0];
    double sum = 0;
    for (int j = 0; j < k; ++j) sum += row[j];
    score[i] = sum / k;
  }
  double sum = 0;
  for (double d : nearest) sum += d;
  s->mean_spacing = sum / n;
  s->median_spacing = Median(nearest);
  s->p90_spacing = Quantile(nearest, 0.9);
  const int bins = options.spacing_bins;
  const double width = s->median_spacing > 0
                           ? 5.0 * s->median_spacing / bins
                           : std::max(s->p90_spacing, 1e-12) / bins;
  s->spacing_histogram =
      EvenHistogram(nearest, 0, width, bins, "Point spacing",
                    "distance to the nearest other point (last bin: beyond)");

  double mean = 0;
  for (double v : score) mean += v;
  mean /= n;
  double var = 0;
  for (double v : score) var += (v - mean) * (v - mean);
  const double std = std::sqrt(var / n);
  s->median_outlier_score = Median(score);
  s->min_score_ratio = options.min_score_ratio;
  s->outlier_threshold =
      std::max(mean + options.outlier_std_ratio * std,
               options.min_score_ratio * s->median_outlier_score);
  for (double v : score) s->outliers += v > s->outlier_threshold;
  s->outlier_share = static_cast<double>(s->outliers) / n;
}

void AddDensity(const NeighbourIndex& index,
                const CloudStatisticsOptions& options, CloudStatistics* s) {
  s->density_radius = options.density_radius_spacings * s->median_spacing;
  const std::vector<uint32_t> counts = index.CountWithinRadius(
      static_cast<float>(s->density_radius), options.threads);
  std::vector<double> samples(counts.begin(), counts.end());
  s->median_density = Median(samples);
  // Up to twice the 99th percentile, so a few dense clumps do not squash
  // the rest into one bar.
  const double top = std::max(1.0, 2 * Quantile(samples, 0.99));
  std::vector<double> clipped = samples;
  for (double& v : clipped) v = std::min(v, top);
  char label[96];
  std::snprintf(label, sizeof(label),
                "neighbours within %g median spacings (last bin: and more)",
                options.density_radius_spacings);
  s->density_histogram = IntegerHistogram(clipped, "Local density", label);
}

}  // namespace

std::string CloudStatisticsOptions::Check() const {
  if (threads < 1) return "threads must be at least 1";
  if (outlier_k < 1) return "outlier_k must be at least 1";
  if (!(outlier_std_ratio >= 0)) return "outlier_std_ratio must be >= 0";
  if (!(min_score_ratio >= 0)) return "min_score_ratio must be >= 0";
  if (!(density_radius_spacings > 0)) {
    return "density_radius_spacings must be > 0";
  }
  if (spacing_bins < 1) return "spacing_bins must be at least 1";
  return "";
}

CloudStatistics ComputeCloudStatistics(const PointCloud& cloud,
                                       const CloudStatisticsOptions& options) {
  if (const std::string why = options.Check(); !why.empty()) {
    throw std::invalid_argument("CloudStatisticsOptions: " + why);
  }
  CloudStatistics s;
  s.points = cloud.xyz.size();
  if (s.points == 0) return s;
  AddExtentAndCentroid(cloud, &s);
  if (s.points < 2) return s;  // no neighbours to measure
  const NeighbourIndex index(cloud.xyz);
  AddNeighbourStatistics(index, options, &s);
  AddDensity(index, options, &s);
  return s;
}

}  // namespace vantage
