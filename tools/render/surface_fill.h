// Turns a z-buffered splat picture of a sparse cloud into something that
// reads as a surface: the background pixels between the splats, inside the
// cloud's silhouette, get the colour and depth of the nearest surface around
// them (pull-push interpolation, Grossman & Dally 1998), while the outline
// stays crisp and empty regions (sky, real gaps wider than the fill radius)
// stay background.
#pragma once

#include <opencv2/core.hpp>

namespace vantage {

struct SurfaceFillOptions {
  // At the finest scale, gaps up to about twice this many pixels across
  // are closed (a pixel is filled only when points lie on several sides of
  // it within this distance) ...
  int radius_px = 8;
  // ... where the (2 radius + 1)^2 window holds at least this many points,
  // so that a few stray points in the sky do not become a patch.
  int min_points_in_window = 8;
  // Scale k closes sparser regions with a radius 2^k times larger.
  int scales = 3;
  // Background wholly enclosed by the surface is filled up to this share
  // of the tile.
  double max_hole_share = 0.01;
  // Pull-push blends samples only within this depth of the nearest one in
  // each cell, so a surface's holes take its own colour, not the colour of
  // what lies behind it. Same units as the depth buffer.
  float depth_tolerance = 1;
};

// `colour` (CV_8UC3) and `depth` (CV_32F, +inf where empty) of one tile;
// `points` (CV_8U) is non-zero at the pixels where a point's centre
// landed. Filled pixels get a colour and a depth; returns how many.
int FillSurfaceGaps(const cv::Mat& points, const SurfaceFillOptions& options,
                    cv::Mat* colour, cv::Mat* depth);

}  // namespace vantage
