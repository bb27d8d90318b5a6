// Global positioning: every camera centre and a set of 3D points at once,
// from the viewing directions of the points alone, once the rotations are
// known (GLOMAP's formulation: Pan, Barath, Pollefeys, Schonberger,
// "Global Structure-from-Motion Revisited", ECCV 2024).
//
// Each observation of point X in camera c gives the unit ray d (pixel ->
// undistorted -> rotated into the world frame) and the residual
//     r = d - s (X - c),   s >= 0 one scale per observation,
// so no relative translation, nor its scale, is needed: the scale of each
// ray is free. With s at its optimum |r| <= 1, so the residual is bounded
// whatever the start, and a Huber loss on top keeps wrong tracks from
// dominating; that is why it converges from random positions (uniform in a
// cube) without any initialisation. Solved with Ceres (sparse Schur: the
// scales, one per residual, are eliminated first).
#pragma once

#include <Eigen/Core>
#include <cstdint>
#include <string>
#include <vector>

namespace vantage {

struct PositioningObservation {
  uint32_t camera = 0;  // index into the result's centres
  uint32_t point = 0;   // index into the result's points
  Eigen::Vector3d direction = Eigen::Vector3d::UnitZ();  // world frame, unit
  double weight = 1;  // scales the residual (uncertain intrinsics: < 1)
};

// A pair's relative translation as one more ray: from camera `observer`,
// camera `target` lies along `direction` (world frame, unit), at a free
// scale, r = d - s (c_target - c_observer).
struct CameraDirection {
  uint32_t observer = 0;
  uint32_t target = 0;
  Eigen::Vector3d direction = Eigen::Vector3d::UnitZ();
  double weight = 1;
};

struct GlobalPositioningOptions {
  // Huber scale on |r|, a distance between unit vectors: about the sine of
  // the angle between the ray and the estimate, so 0.1 is about 6 degrees,
  // far above pixel noise at any focal length and far below a wrong
  // match's typical tens of degrees.
  double loss_scale = 0.1;
  int max_iterations = 200;
  double function_tolerance = 1e-6;  // relative cost decrease to stop
  uint32_t seed = 0;  // the random start; the same seed, the same result
  // Threads of our solver's elimination and sums, and of the Ceres
  // reference's residual evaluation: the same bits on any count in both
  // (ours sums in fixed chunks and block rows, Ceres' residuals each write
  // their own rows).
  int threads = 1;
  // Ceres' Levenberg-Marquardt instead of ours (the reference, for tests).
  bool use_ceres = false;
  std::string Check() const;
};

struct GlobalPositioningResult {
  std::vector<Eigen::Vector3d> centers;  // per camera index
  std::vector<Eigen::Vector3d> points;   // per point index
  int iterations = 0;
  double initial_cost = 0;
  double final_cost = 0;
  bool usable = false;  // Ceres returned a usable solution
  std::string message;  // Ceres' reason for stopping
};

// `camera_directions` (ours only; the Ceres reference ignores them) add
// the pairs' translations to the point rays. `initial_centers` (one per
// camera, or empty for GLOMAP's uniform random start) is where the centres
// start (e.g. SpanningTreeCenters); the points then start where their rays
// pass closest (a point whose rays are within a degree of parallel: along
// its first ray at the median depth) and each scale at 1 / the ray's depth.
GlobalPositioningResult PositionCamerasAndPoints(
    size_t num_cameras, size_t num_points,
    const std::vector<PositioningObservation>& observations,
    const GlobalPositioningOptions& options = {},
    const std::vector<CameraDirection>& camera_directions = {},
    const std::vector<Eigen::Vector3d>& initial_centers = {});

}  // namespace vantage
