#include "tools/render/surface_fill.h"

#include <gtest/gtest.h>

#include <cmath>
#include <limits>
#include <random>

namespace vantage {
namespace {

constexpr float kEmpty = std::numeric_limits<float>::infinity();

struct Tile {
  cv::Mat colour, depth, points;
  explicit Tile(int side)
      : colour(side, side, CV_8UC3, cv::Scalar(0, 0, 0)),
        depth(side, side, CV_32F, cv::Scalar(kEmpty)),
        points(cv::Mat::zeros(side, side, CV_8U)) {}
  void Put(int x, int y, float z, const cv::Vec3b& c) {
    if (z >= depth.at<float>(y, x)) return;
    depth.at<float>(y, x) = z;
    colour.at<cv::Vec3b>(y, x) = c;
    points.at<uchar>(y, x) = 255;
  }
  bool Filled(int x, int y) const {
    return std::isfinite(depth.at<float>(y, x));
  }
};

SurfaceFillOptions Options() {
  SurfaceFillOptions o;
  o.radius_px = 15;  // 2.5 x the 6 px spacing, as the renderer picks
  o.min_points_in_window = 10;
  o.scales = 1;
  o.depth_tolerance = 1;
  return o;
}

// A square sampled every 6 px (red left half, blue right half) and a few
// stray points around it: the square becomes solid with its colours, its
// outline does not grow, the strays stay single points.
TEST(SurfaceFillTest, ClosesASampledSquareButNotTheStrayPointsAround) {
  Tile t(400);
  const cv::Vec3b red(0, 0, 255), blue(255, 0, 0);
  for (int y = 100; y <= 298; y += 6) {
    for (int x = 100; x <= 298; x += 6) t.Put(x, y, 1, x < 200 ? red : blue);
  }
  std::mt19937 rng(4);
  int strays = 0;
  for (int i = 0; i < 40; ++i) {  // 40 points in the band around the square
    const int x = rng() % 400, y = rng() % 400;
    if (x > 60 && x < 340 && y > 60 && y < 340) continue;
    t.Put(x, y, 1, cv::Vec3b(0, 255, 0));
    ++strays;
  }
  const int filled = FillSurfaceGaps(t.points, Options(), &t.colour, &t.depth);
  EXPECT_GT(filled, 0);
  int inside = 0, inside_filled = 0, outside_filled = 0, left = 0, red_left = 0;
  for (int y = 0; y < 400; ++y) {
    for (int x = 0; x < 400; ++x) {
      const bool in = x >= 100 && x <= 298 && y >= 100 && y <= 298;
      if (in) {
        ++inside;
        inside_filled += t.Filled(x, y);
        if (x < 190 && t.Filled(x, y)) {
          ++left;
          const cv::Vec3b c = t.colour.at<cv::Vec3b>(y, x);
          red_left += c[2] > 200 && c[0] < 55;
        }
      } else {
        outside_filled += t.Filled(x, y);
      }
    }
  }
  // All but about a pixel along the outline (distance transforms are
  // approximate): 98 % measured.
  EXPECT_GT(inside_filled, 0.97 * inside);
  EXPECT_EQ(red_left, left);  // the red half stays red
  // Only the strays themselves, not a patch around them.
  EXPECT_EQ(outside_filled, strays);
}

// Front points (depth 1, green) interleaved with farther ones (depth 50,
// magenta): holes take the front surface's colour.
TEST(SurfaceFillTest, HolesTakeTheNearestSurface) {
  Tile t(200);
  const cv::Vec3b front(0, 255, 0), back(255, 0, 255);
  for (int y = 20; y < 180; y += 6) {
    for (int x = 20; x < 180; x += 6) {
      t.Put(x, y, 1, front);
      t.Put(x + 3, y + 3, 50, back);
    }
  }
  const cv::Mat before = t.depth.clone();
  FillSurfaceGaps(t.points, Options(), &t.colour, &t.depth);
  int holes = 0, front_like = 0;
  for (int y = 30; y < 170; ++y) {
    for (int x = 30; x < 170; ++x) {
      if (std::isfinite(before.at<float>(y, x))) continue;
      ++holes;
      const cv::Vec3b c = t.colour.at<cv::Vec3b>(y, x);
      front_like += c[1] > 200 && c[0] < 55 && c[2] < 55;
      EXPECT_LT(t.depth.at<float>(y, x), 2) << x << " " << y;
    }
  }
  ASSERT_GT(holes, 0);
  EXPECT_EQ(front_like, holes);
}

// A featureless patch wholly inside a surface is filled even when wider
// than the closing; the same gap open to the tile's edge is not.
TEST(SurfaceFillTest, FillsEnclosedHolesOnly) {
  Tile t(300);
  for (int y = 10; y < 290; y += 5) {
    for (int x = 10; x < 290; x += 5) {
      const bool hole = x > 100 && x < 160 && y > 100 && y < 160;
      const bool channel = y > 220 && y < 260;  // open at both ends
      if (!hole && !channel) t.Put(x, y, 1, cv::Vec3b(90, 90, 90));
    }
  }
  SurfaceFillOptions o = Options();
  o.radius_px = 12;
  o.max_hole_share = 0.05;
  FillSurfaceGaps(t.points, o, &t.colour, &t.depth);
  EXPECT_TRUE(t.Filled(130, 130));
  EXPECT_FALSE(t.Filled(150, 240));
  o.max_hole_share = 0.01;  // the 60 x 60 hole is 4 % of the tile
  Tile u(300);
  for (int y = 10; y < 290; y += 5) {
    for (int x = 10; x < 290; x += 5) {
      if (!(x > 100 && x < 160 && y > 100 && y < 160)) {
        u.Put(x, y, 1, cv::Vec3b(90, 90, 90));
      }
    }
  }
  FillSurfaceGaps(u.points, o, &u.colour, &u.depth);
  EXPECT_FALSE(u.Filled(130, 130));
}

}  // namespace
}  // namespace vantage
