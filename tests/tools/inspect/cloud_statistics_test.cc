// Cloud statistics on synthetic clouds whose answers are known: a grid of
// known spacing, a box of known extent, far outliers added to a grid.
#include "tools/inspect/cloud_statistics.h"

#include <gtest/gtest.h>

#include <cmath>
#include <numeric>
#include <random>

#include "tools/inspect/neighbour_search.h"

namespace vantage {
namespace {

// n x n x n points `spacing` apart from the origin.
PointCloud Grid(int n, float spacing) {
  PointCloud cloud;
  for (int i = 0; i < n; ++i) {
    for (int j = 0; j < n; ++j) {
      for (int k = 0; k < n; ++k) {
        cloud.xyz.emplace_back(i * spacing, j * spacing, k * spacing);
      }
    }
  }
  return cloud;
}

double Total(const Histogram& h) {
  return std::accumulate(h.counts.begin(), h.counts.end(), 0.0);
}

TEST(CloudStatistics, GridSpacingIsExact) {
  const PointCloud cloud = Grid(12, 0.25f);
  const CloudStatistics s = ComputeCloudStatistics(cloud, {});
  EXPECT_EQ(s.points, 12u * 12 * 12);
  EXPECT_DOUBLE_EQ(s.median_spacing, 0.25);
  EXPECT_DOUBLE_EQ(s.mean_spacing, 0.25);  // every point has one at 0.25
  EXPECT_DOUBLE_EQ(s.p90_spacing, 0.25);
  EXPECT_DOUBLE_EQ(s.density_radius, 0.5);  // 2 median spacings
  // Off the faces (1000 of the 1728 points): 6 at 1, 12 at sqrt 2 and 8 at
  // sqrt 3 spacings are within 2; those at exactly 2 are not.
  EXPECT_DOUBLE_EQ(s.median_density, 26);
  EXPECT_EQ(Total(s.spacing_histogram), s.points);
  EXPECT_EQ(Total(s.density_histogram), s.points);
  EXPECT_FALSE(s.has_colour);
}

TEST(CloudStatistics, GridAndBoxGiveExtentAndCentroid) {
  // A 10 x 10 x 10 grid of spacing 0.5, moved and stretched along z: the
  // box is known exactly and the centroid is its centre.
  PointCloud cloud = Grid(10, 0.5f);
  for (Eigen::Vector3f& p : cloud.xyz) {
    p = Eigen::Vector3f(p.x() - 1.0f, p.y() + 2.0f, 4.0f * p.z() + 10.0f);
  }
  const CloudStatistics s = ComputeCloudStatistics(cloud, {});
  EXPECT_EQ(s.min, Eigen::Vector3d(-1, 2, 10));
  EXPECT_EQ(s.max, Eigen::Vector3d(3.5, 6.5, 28));
  EXPECT_EQ(s.size, Eigen::Vector3d(4.5, 4.5, 18));
  EXPECT_DOUBLE_EQ(s.diagonal, std::sqrt(4.5 * 4.5 * 2 + 18 * 18));
  EXPECT_NEAR((s.centroid - Eigen::Vector3d(1.25, 4.25, 19)).norm(), 0, 1e-9);
  EXPECT_DOUBLE_EQ(s.median_spacing, 0.5);  // along x and y; z is 2 apart
}

TEST(CloudStatistics, FarOutliersAreDetected) {
  PointCloud cloud = Grid(20, 1.0f);  // 8000 points in a 19-unit cube
  std::mt19937 rng(7);
  std::uniform_real_distribution<float> angle(0, 2 * M_PI), height(-1, 1);
  std::uniform_real_distribution<float> radius(200, 400);
  const int num_outliers = 80;  // 1% of the grid
  for (int i = 0; i < num_outliers; ++i) {
    const float z = height(rng), a = angle(rng), r = radius(rng);
    const float xy = std::sqrt(1 - z * z);
    cloud.xyz.emplace_back(10 + r * xy * std::cos(a), 10 + r * xy * std::sin(a),
                           10 + r * z);
  }
  const CloudStatistics s = ComputeCloudStatistics(cloud, {});
  EXPECT_EQ(s.outlier_k, 16);
  EXPECT_DOUBLE_EQ(s.outlier_std_ratio, 3.0);
  // Every far point, and (nearly) nothing of the grid.
  EXPECT_GE(s.outliers, static_cast<size_t>(num_outliers) * 95 / 100);
  EXPECT_LE(s.outliers, static_cast<size_t>(num_outliers) * 105 / 100);
  EXPECT_NEAR(s.outlier_share, num_outliers / 8080.0, 0.001);
  EXPECT_DOUBLE_EQ(s.median_spacing, 1.0);  // the outliers do not move it

  // With no outliers the spread of the score is tiny, and mean + 3 std
  // alone would flag the cube's edges; twice the median score does not.
  const CloudStatistics clean = ComputeCloudStatistics(Grid(20, 1.0f), {});
  EXPECT_EQ(clean.outliers, 0u);
  CloudStatisticsOptions pcl_only;
  pcl_only.min_score_ratio = 0;
  EXPECT_GT(ComputeCloudStatistics(Grid(20, 1.0f), pcl_only).outliers, 0u);
}

TEST(CloudStatistics, ColourAndThreadCountDoNotChangeResults) {
  PointCloud cloud;
  std::mt19937 rng(3);
  std::uniform_real_distribution<float> u(-5, 5);
  for (int i = 0; i < 5000; ++i) {
    cloud.xyz.emplace_back(u(rng), u(rng), 0.1f * u(rng));
    cloud.rgb.push_back({static_cast<uint8_t>(i % 2 ? 200 : 100), 50, 0});
  }
  CloudStatisticsOptions one, two;
  one.threads = 1;
  two.threads = 2;
  const CloudStatistics a = ComputeCloudStatistics(cloud, one);
  const CloudStatistics b = ComputeCloudStatistics(cloud, two);
  EXPECT_TRUE(a.has_colour);
  EXPECT_EQ(a.mean_colour, Eigen::Vector3d(150, 50, 0));
  EXPECT_EQ(a.median_spacing, b.median_spacing);
  EXPECT_EQ(a.mean_spacing, b.mean_spacing);
  EXPECT_EQ(a.outliers, b.outliers);
  EXPECT_EQ(a.outlier_threshold, b.outlier_threshold);
  EXPECT_EQ(a.density_histogram.counts, b.density_histogram.counts);
  EXPECT_EQ(a.spacing_histogram.counts, b.spacing_histogram.counts);
}

TEST(CloudStatistics, TinyClouds) {
  PointCloud one;
  one.xyz.emplace_back(1, 2, 3);
  const CloudStatistics s = ComputeCloudStatistics(one, {});
  EXPECT_EQ(s.points, 1u);
  EXPECT_EQ(s.centroid, Eigen::Vector3d(1, 2, 3));
  EXPECT_EQ(s.median_spacing, 0);

  PointCloud two = one;
  two.xyz.emplace_back(1, 2, 5);
  const CloudStatistics t = ComputeCloudStatistics(two, {});
  EXPECT_EQ(t.outlier_k, 1);  // only one neighbour exists
  EXPECT_DOUBLE_EQ(t.median_spacing, 2);
  EXPECT_EQ(t.outliers, 0u);

  EXPECT_EQ(ComputeCloudStatistics(PointCloud(), {}).points, 0u);
}

TEST(CloudStatistics, RejectsBadOptions) {
  CloudStatisticsOptions options;
  options.outlier_k = 0;
  EXPECT_THROW(ComputeCloudStatistics(Grid(3, 1), options),
               std::invalid_argument);
}

TEST(NeighbourIndex, CountsAndDistancesOnAGrid) {
  const PointCloud cloud = Grid(9, 1.0f);
  const NeighbourIndex index(cloud.xyz);
  // The centre (4, 4, 4) sees every lattice point at squared distance 1 to
  // 8 (6 + 12 + 8 + 6 + 24 + 24 + 12); those at exactly 3 are not counted.
  const size_t centre = (4 * 9 + 4) * 9 + 4;
  const std::vector<uint32_t> counts = index.CountWithinRadius(3.0f, 2);
  EXPECT_EQ(counts[centre], 92u);
  EXPECT_EQ(counts[0], 0u + 3 + 3 + 1 + 3 + 6 + 3 + 3);  // a corner's octant
  const std::vector<float> d = index.NeighbourDistances(7, 2);
  for (int j = 0; j < 6; ++j) EXPECT_EQ(d[centre * 7 + j], 1.0f);
  EXPECT_FLOAT_EQ(d[centre * 7 + 6], std::sqrt(2.0f));
  // Duplicates: the other copy is at distance 0, the point itself skipped.
  PointCloud twice = cloud;
  twice.xyz.push_back(cloud.xyz[centre]);
  const NeighbourIndex dup(twice.xyz);
  EXPECT_EQ(dup.NeighbourDistances(1, 2)[centre], 0.0f);
  EXPECT_EQ(dup.NearestDistances({Eigen::Vector3f(4, 4, 4.25f)}, 1)[0], 0.25f);
}

}  // namespace
}  // namespace vantage
