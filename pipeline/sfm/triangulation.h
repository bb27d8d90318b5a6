// Multi-view triangulation of one point and the checks a new 3D point must
// pass: positive depth in every view, a wide enough triangulation angle,
// and a small reprojection error.
#pragma once

#include <optional>
#include <vector>

#include <Eigen/Core>

#include "pipeline/model/reconstruction.h"

namespace vantage {

struct TriangulationOptions {
  double min_angle_deg = 1.5;      // widest ray pair must reach this
  double max_reprojection_px = 4;  // per view, else the view is not linked
  std::string Check() const;
};

// Linear (DLT) triangulation from world-to-camera poses and normalised
// image points (x/z, y/z); nullopt if the system is degenerate.
std::optional<Eigen::Vector3d> TriangulateDlt(
    const std::vector<const Pose*>& poses,
    const std::vector<Eigen::Vector2d>& normalized);

// Angle in degrees at `point` between the rays to two camera centres.
double TriangulationAngleDeg(const Eigen::Vector3d& center1,
                             const Eigen::Vector3d& center2,
                             const Eigen::Vector3d& point);

// The largest pairwise triangulation angle over the given centres.
double MaxTriangulationAngleDeg(const std::vector<Eigen::Vector3d>& centers,
                                const Eigen::Vector3d& point);

struct TriangulatedPoint {
  Eigen::Vector3d xyz;
  std::vector<size_t> accepted;  // indices of the views that pass checks
};

// Triangulates the feature `elements` (images must be registered in
// `reconstruction`) and keeps the views that pass the checks; nullopt if
// fewer than two views pass or the angle is too small.
std::optional<TriangulatedPoint> TriangulateTrack(
    const Reconstruction& reconstruction,
    const std::vector<TrackElement>& elements,
    const TriangulationOptions& options);

}  // namespace vantage
