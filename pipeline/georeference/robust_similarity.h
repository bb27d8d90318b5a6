// A similarity (scale, rotation, translation) from model positions onto
// measured positions in metres (camera centres onto GPS fixes, triangulated
// ground control points onto their surveyed coordinates), robust to a few
// wrong measurements: RANSAC on samples of three pairs, each solved by
// Umeyama's method (pipeline/sfm/model_alignment.h), a pair an inlier when
// the mapped model position lies within `inlier_threshold_m` of its
// measurement, then least squares on the inliers (twice, re-scoring).
// Samples are every triple when there are few pairs, else seeded random
// triples: the result is the same on every run.
#pragma once

#include <Eigen/Core>
#include <cstdint>
#include <string>
#include <vector>

#include "pipeline/sfm/model_alignment.h"

namespace vantage {

struct RobustSimilarityOptions {
  double inlier_threshold_m = 10;  // distance after the fit, metres
  int max_samples = 2000;          // random triples when there are more
  uint32_t seed = 0;
  // Inliers (nearly) on one line are a fit too, whose rotation about the
  // line is arbitrary (`on_a_line` says so): for a caller that fixes that
  // roll by other means (the GPS path: the cameras held level).
  bool allow_on_a_line = false;
};

struct RobustSimilarity {
  bool found = false;
  std::string why;  // when not found: the reason, for a one-line error
  Similarity3 model_to_measured;
  std::vector<bool> inlier;        // per pair
  std::vector<double> residual_m;  // per pair, |s(model) - measured|
  int inliers = 0;
  double rms_m = 0;             // over the inliers, 3D
  double horizontal_rms_m = 0;  // east-north (the first two coordinates)
  double vertical_rms_m = 0;    // up
  // The inliers' spread across their best line, RMS metres, and whether it
  // is below half the inlier threshold (the noise then decides the roll
  // about the line); the line's direction in the measured frame.
  double spread_across_line_m = 0;
  bool on_a_line = false;
  Eigen::Vector3d line_direction = Eigen::Vector3d::UnitX();
};

// `measured` must be a local Cartesian frame in metres (east, north, up).
// Not found with fewer than three pairs, fewer than three inliers, or
// (unless allowed) inliers nearly on one line: their spread across the
// best line below half the inlier threshold leaves the rotation about it
// to the noise.
RobustSimilarity FitRobustSimilarity(
    const std::vector<Eigen::Vector3d>& model,
    const std::vector<Eigen::Vector3d>& measured,
    const RobustSimilarityOptions& options);

// Recomputes `fit`'s residuals and RMS for its similarity as it is now
// (after a caller changed it), keeping its inlier set.
void RescoreSimilarity(const std::vector<Eigen::Vector3d>& model,
                       const std::vector<Eigen::Vector3d>& measured,
                       RobustSimilarity* fit);

}  // namespace vantage
