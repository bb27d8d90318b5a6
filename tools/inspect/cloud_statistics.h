// The numbers that describe a point cloud at a glance: size and place,
// colour, point spacing, outliers and local density.
#pragma once

#include <Eigen/Core>
#include <cstddef>
#include <string>

#include "io/ply/ply_io.h"
#include "tools/render/histogram_plot.h"

namespace vantage {

struct CloudStatisticsOptions {
  int threads = 2;  // for the k-d tree queries (results do not depend on it)
  // Outliers as in PCL's StatisticalOutlierRemoval: a point is an outlier
  // when the mean distance to its k nearest neighbours exceeds the mean of
  // that score over the cloud plus std_ratio standard deviations.
  // The score must also exceed min_score_ratio times the median score: on
  // a cloud with almost no spread (a perfect grid) the first test alone
  // flags its edges.
  int outlier_k = 16;
  double outlier_std_ratio = 3.0;
  double min_score_ratio = 2.0;
  // Density: neighbours within this many median spacings of each point.
  double density_radius_spacings = 2.0;
  int spacing_bins = 30;  // spacing histogram: bins of median / 6 up to 5x

  std::string Check() const;  // empty if valid, else what is wrong
};

struct CloudStatistics {
  size_t points = 0;
  Eigen::Vector3d min = Eigen::Vector3d::Zero();  // axis-aligned bounding box
  Eigen::Vector3d max = Eigen::Vector3d::Zero();
  Eigen::Vector3d size = Eigen::Vector3d::Zero();  // max - min
  double diagonal = 0;                             // |size|, the extent
  Eigen::Vector3d centroid = Eigen::Vector3d::Zero();
  bool has_colour = false;
  Eigen::Vector3d mean_colour = Eigen::Vector3d::Zero();  // 0..255, RGB

  // Distance from each point to its nearest other point.
  double median_spacing = 0;
  double mean_spacing = 0;
  double p90_spacing = 0;
  Histogram spacing_histogram;

  int outlier_k = 0;  // as used (smaller than asked for tiny clouds)
  double outlier_std_ratio = 0;
  double outlier_threshold = 0;  // on the mean k-neighbour distance
  double median_outlier_score = 0;
  double min_score_ratio = 0;
  size_t outliers = 0;
  double outlier_share = 0;  // outliers / points

  double density_radius = 0;  // density_radius_spacings * median spacing
  double median_density = 0;  // neighbours within density_radius
  Histogram density_histogram;
};

// Throws std::invalid_argument for bad options; an empty cloud gives zeros.
CloudStatistics ComputeCloudStatistics(const PointCloud& cloud,
                                       const CloudStatisticsOptions& options);

}  // namespace vantage
