// The virtual cameras of a rendering: orthographic, one per picture tile.
// Orthographic because the view is then framed exactly by the scene's
// robust box whatever its depth, nothing can sit behind the eye or be
// clipped by a near plane, and the top view reads as a plan with one scale.
#pragma once

#include <Eigen/Core>
#include <opencv2/core.hpp>
#include <string>
#include <vector>

#include "tools/render/scene_frame.h"
#include "tools/render/scene_render.h"

namespace vantage {

struct ViewCamera {
  std::string label;             // e.g. "front"
  cv::Rect tile;                 // where in the picture, px
  Eigen::Vector3d look;          // unit viewing direction
  Eigen::Vector3d screen_right;  // unit, world direction of +x
  Eigen::Vector3d screen_down;   // unit, world direction of +y
  Eigen::Vector3d centre;        // world point at the tile centre
  double pixels_per_unit = 1;

  // Picture pixel (x right, y down) of a world point.
  Eigen::Vector2d Project(const Eigen::Vector3d& world) const {
    const Eigen::Vector3d d = world - centre;
    return {tile.x + 0.5 * tile.width + pixels_per_unit * d.dot(screen_right),
            tile.y + 0.5 * tile.height + pixels_per_unit * d.dot(screen_down)};
  }
  // Distance along the viewing direction (larger: farther).
  double Depth(const Eigen::Vector3d& world) const {
    return (world - centre).dot(look);
  }
};

// Where a view looks and what it must show, independent of the picture
// size: the dense part of the cloud (the densest cells of a grid over the
// 1st-99th percentile box of the projected points that hold 85% of them,
// and the camera centres inside it) seen along `look`. The PNG renders
// scale it into their tiles; the HTML viewer places its perspective camera
// so that it fills the window the same way.
struct ViewFraming {
  Eigen::Vector3d look;          // unit viewing direction
  Eigen::Vector3d screen_right;  // unit, world direction of +x
  Eigen::Vector3d screen_down;   // unit, world direction of +y
  // World point at the middle of the view, at the median depth of the
  // points in the dense box.
  Eigen::Vector3d centre;
  double width = 1;   // extent along screen_right, world units
  double height = 1;  // extent along screen_down
  double margin = 0;  // share of the picture left empty on each side
};

// The framing of the front view (the default of both the PNG render and
// the viewer): along the frame's forward direction, up being its up.
ViewFraming FrontViewFraming(const PointCloud& cloud,
                             const Reconstruction* reconstruction,
                             const SceneFrame& frame);

// The tiles of `options.view` (one, or a 2x2 grid for kOrbit), each framed
// on the 1st-99th percentile box of the projected points (and the camera
// centres when they are near), with a margin.
std::vector<ViewCamera> MakeViewCameras(const PointCloud& cloud,
                                        const Reconstruction* reconstruction,
                                        const SceneFrame& frame,
                                        const RenderOptions& options);

}  // namespace vantage
