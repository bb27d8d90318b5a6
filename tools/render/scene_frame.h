// Where a scene is and which way is up, shared by the PNG renderer and the
// HTML viewer so that both show the same default view.
//
// With registered cameras, "up" is the mean of the images' up vectors (-y
// of each camera frame: photos are taken mostly upright) and "forward" the
// cameras' mean viewing direction, made orthogonal to up.
//
// A bare cloud has no up. Its principal axes give a guess: the
// smallest-variance axis is the normal of the dominant surface. For a
// terrain that normal is up, but for a facade (the usual photogrammetry
// subject) it is horizontal, so calling it "up" would make the front view
// an edge-on strip. We therefore look ALONG the smallest axis (forward: the
// front view faces the dominant surface, which reads well for both) and take
// the middle axis as up (a facade is usually wider than tall, so its middle
// axis is the vertical). PCA signs are arbitrary; we pick the ones that match
// COLMAP-style worlds (y down, z forward in the first camera).
#pragma once

#include <Eigen/Core>

#include "io/ply/ply_io.h"
#include "pipeline/model/reconstruction.h"

namespace vantage {

struct SceneFrame {
  Eigen::Vector3d centre = Eigen::Vector3d::Zero();    // middle of robust box
  Eigen::Vector3d up = -Eigen::Vector3d::UnitY();      // unit
  Eigen::Vector3d forward = Eigen::Vector3d::UnitZ();  // unit, _|_ up
  Eigen::Vector3d right = Eigen::Vector3d::UnitX();    // forward x up
  // Diagonal of the box between the 1st and 99th percentiles of the points
  // on each world axis (stray points do not count); > 0.
  double extent = 1;
  bool from_cameras = false;  // up/forward came from registered images
};

// `reconstruction` may be null or have no registered images.
SceneFrame ComputeSceneFrame(const PointCloud& cloud,
                             const Reconstruction* reconstruction);

// Registered images of `reconstruction` (none for null).
std::vector<const Image*> RegisteredImagesOf(
    const Reconstruction* reconstruction);

// The q-quantile (0..1) of `values`, reordering them; 0 when empty.
double Quantile(std::vector<double>& values, double q);

}  // namespace vantage
