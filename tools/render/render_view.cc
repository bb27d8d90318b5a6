#include "tools/render/render_view.h"

#include <Eigen/Geometry>
#include <algorithm>
#include <cmath>

namespace vantage {
namespace {

constexpr double kPi = 3.14159265358979323846;
// Orbit tiles look down on the scene a little, so that its depth shows.
constexpr double kOrbitElevationDeg = 25;
// Share of the tile left empty on each side of the framed box.
constexpr double kMargin = 0.05;
constexpr size_t kMaxFramingSample = 200'000;
// Framing: the densest cells of a grid over the 1st-99th percentile box
// that together hold this share of the points. Sparse far structure (sky,
// a distant building) then falls at the edge or outside instead of
// shrinking the subject; a percentile box alone keeps it when it holds
// more than a few per cent of the points.
constexpr double kFramedShare = 0.85;
constexpr int kFramingGrid = 48;
// See Frame().
constexpr double kCameraReach = 0.0;

struct Direction {
  std::string label;
  Eigen::Vector3d look;
  Eigen::Vector3d screen_up;
};

std::vector<Direction> Directions(RenderView view, const SceneFrame& f) {
  switch (view) {
    case RenderView::kTop:
      return {{"top", -f.up, f.forward}};
    case RenderView::kSide:
      return {{"side", f.right, f.up}};
    case RenderView::kOrbit: {
      std::vector<Direction> out;
      const double el = kOrbitElevationDeg * kPi / 180;
      for (int k = 0; k < 4; ++k) {
        const double az = k * kPi / 2;
        const Eigen::Vector3d horizontal =
            std::cos(az) * f.forward + std::sin(az) * f.right;
        const Eigen::Vector3d look =
            std::cos(el) * horizontal - std::sin(el) * f.up;
        out.push_back({"orbit " + std::to_string(90 * k) + " deg", look, f.up});
      }
      return out;
    }
    case RenderView::kFront:
      break;
  }
  return {{"front", f.forward, f.up}};
}

// The box of the densest cells holding kFramedShare of the points (see
// above), in screen units.
void DenseBox(std::vector<double> xs, std::vector<double> ys, double* x_lo,
              double* x_hi, double* y_lo, double* y_hi) {
  std::vector<double> work = xs;
  const double bx0 = Quantile(work, 0.01), bx1 = Quantile(work, 0.99);
  work = ys;
  const double by0 = Quantile(work, 0.01), by1 = Quantile(work, 0.99);
  const double sx = std::max(bx1 - bx0, 1e-12) / kFramingGrid;
  const double sy = std::max(by1 - by0, 1e-12) / kFramingGrid;
  std::vector<int> counts(kFramingGrid * kFramingGrid, 0);
  int inside = 0;
  for (size_t i = 0; i < xs.size(); ++i) {
    const int cx = static_cast<int>(std::floor((xs[i] - bx0) / sx));
    const int cy = static_cast<int>(std::floor((ys[i] - by0) / sy));
    if (cx < 0 || cy < 0 || cx >= kFramingGrid || cy >= kFramingGrid) continue;
    ++counts[cy * kFramingGrid + cx];
    ++inside;
  }
  std::vector<int> order(counts.size());
  for (size_t i = 0; i < order.size(); ++i) order[i] = static_cast<int>(i);
  std::sort(order.begin(), order.end(),
            [&](int a, int b) { return counts[a] > counts[b]; });
  int gx0 = kFramingGrid, gx1 = -1, gy0 = kFramingGrid, gy1 = -1, taken = 0;
  for (int cell : order) {
    if (taken >= kFramedShare * inside || counts[cell] == 0) break;
    taken += counts[cell];
    gx0 = std::min(gx0, cell % kFramingGrid);
    gx1 = std::max(gx1, cell % kFramingGrid);
    gy0 = std::min(gy0, cell / kFramingGrid);
    gy1 = std::max(gy1, cell / kFramingGrid);
  }
  if (gx1 < 0) gx0 = gy0 = 0, gx1 = gy1 = kFramingGrid - 1;
  *x_lo = bx0 + gx0 * sx;
  *x_hi = bx0 + (gx1 + 1) * sx;
  *y_lo = by0 + gy0 * sy;
  *y_hi = by0 + (gy1 + 1) * sy;
}

// The framing along one direction: the dense box of the projected sample
// and the camera centres near it.
ViewFraming FrameDirection(const Direction& dir,
                           const std::vector<Eigen::Vector3d>& sample,
                           const std::vector<Eigen::Vector3d>& camera_centres,
                           const SceneFrame& frame) {
  ViewFraming view;
  view.look = dir.look.normalized();
  Eigen::Vector3d up = dir.screen_up - dir.screen_up.dot(view.look) * view.look;
  if (up.norm() < 1e-9) up = frame.forward;  // looking straight along up
  up.normalize();
  view.screen_down = -up;
  view.screen_right = view.look.cross(up).normalized();
  view.margin = kMargin;

  double x_lo = -0.5 * frame.extent, x_hi = 0.5 * frame.extent;
  double y_lo = x_lo, y_hi = x_hi;
  // Depth of the middle of the view: the median depth of the points in the
  // dense box. An orthographic picture does not depend on it; a
  // perspective one (the viewer) sizes the box at that depth, which must
  // be the dense part's and not that of the whole cloud's box, which stray
  // far points pull away.
  double depth = 0;
  if (!sample.empty()) {
    std::vector<double> xs(sample.size()), ys(sample.size());
    for (size_t i = 0; i < sample.size(); ++i) {
      const Eigen::Vector3d d = sample[i] - frame.centre;
      xs[i] = d.dot(view.screen_right);
      ys[i] = d.dot(view.screen_down);
    }
    DenseBox(xs, ys, &x_lo, &x_hi, &y_lo, &y_hi);
    std::vector<double> depths;
    for (size_t i = 0; i < sample.size(); ++i) {
      if (xs[i] >= x_lo && xs[i] <= x_hi && ys[i] >= y_lo && ys[i] <= y_hi) {
        depths.push_back((sample[i] - frame.centre).dot(view.look));
      }
    }
    depth = Quantile(depths, 0.5);
  }
  // The cameras widen the frame by at most kCameraReach of the dense box
  // on each side: the scene fills the picture, the cameras near it are
  // drawn whole, and those of a long path are cut at the edge rather than
  // shrinking the scene (a camera path is often wider than its subject).
  const double reach_x = kCameraReach * (x_hi - x_lo);
  const double reach_y = kCameraReach * (y_hi - y_lo);
  double cx_lo = x_lo, cx_hi = x_hi, cy_lo = y_lo, cy_hi = y_hi;
  for (const Eigen::Vector3d& c : camera_centres) {
    const Eigen::Vector3d d = c - frame.centre;
    const double x = d.dot(view.screen_right), y = d.dot(view.screen_down);
    if (x < x_lo - reach_x || x > x_hi + reach_x || y < y_lo - reach_y ||
        y > y_hi + reach_y) {
      continue;
    }
    cx_lo = std::min(cx_lo, x);
    cx_hi = std::max(cx_hi, x);
    cy_lo = std::min(cy_lo, y);
    cy_hi = std::max(cy_hi, y);
  }
  view.width = std::max(cx_hi - cx_lo, 1e-9 * frame.extent);
  view.height = std::max(cy_hi - cy_lo, 1e-9 * frame.extent);
  view.centre = frame.centre + 0.5 * (cx_lo + cx_hi) * view.screen_right +
                0.5 * (cy_lo + cy_hi) * view.screen_down + depth * view.look;
  return view;
}

// One tile showing `view` whole, centred.
ViewCamera TileCamera(const std::string& label, const cv::Rect& tile,
                      const ViewFraming& view) {
  ViewCamera cam;
  cam.label = label;
  cam.tile = tile;
  cam.look = view.look;
  cam.screen_right = view.screen_right;
  cam.screen_down = view.screen_down;
  cam.centre = view.centre;
  const double usable = 1 - 2 * view.margin;
  cam.pixels_per_unit = std::min(usable * tile.width / view.width,
                                 usable * tile.height / view.height);
  return cam;
}

// An even sample of the cloud's finite points, for framing.
std::vector<Eigen::Vector3d> FramingSample(const PointCloud& cloud) {
  const size_t n = cloud.xyz.size();
  const size_t stride = std::max<size_t>(1, n / kMaxFramingSample);
  std::vector<Eigen::Vector3d> sample;
  for (size_t i = 0; i < n; i += stride) {
    const Eigen::Vector3d p = cloud.xyz[i].cast<double>();
    if (p.allFinite()) sample.push_back(p);
  }
  return sample;
}

std::vector<Eigen::Vector3d> CameraCentres(
    const Reconstruction* reconstruction) {
  std::vector<Eigen::Vector3d> centres;
  for (const Image* image : RegisteredImagesOf(reconstruction)) {
    centres.push_back(image->pose.Center());
  }
  return centres;
}

}  // namespace

ViewFraming FrontViewFraming(const PointCloud& cloud,
                             const Reconstruction* reconstruction,
                             const SceneFrame& frame) {
  return FrameDirection(Directions(RenderView::kFront, frame)[0],
                        FramingSample(cloud), CameraCentres(reconstruction),
                        frame);
}

std::vector<ViewCamera> MakeViewCameras(const PointCloud& cloud,
                                        const Reconstruction* reconstruction,
                                        const SceneFrame& frame,
                                        const RenderOptions& options) {
  const std::vector<Eigen::Vector3d> sample = FramingSample(cloud);
  const std::vector<Eigen::Vector3d> centres =
      options.draw_cameras ? CameraCentres(reconstruction)
                           : std::vector<Eigen::Vector3d>();
  const std::vector<Direction> dirs = Directions(options.view, frame);
  std::vector<ViewCamera> cams;
  if (dirs.size() == 1) {
    cams.push_back(TileCamera(dirs[0].label,
                              cv::Rect(0, 0, options.width, options.height),
                              FrameDirection(dirs[0], sample, centres, frame)));
    return cams;
  }
  const int tw = options.width / 2, th = options.height / 2;
  for (size_t k = 0; k < dirs.size(); ++k) {
    const cv::Rect tile(static_cast<int>(k % 2) * tw,
                        static_cast<int>(k / 2) * th, tw, th);
    cams.push_back(TileCamera(dirs[k].label, tile,
                              FrameDirection(dirs[k], sample, centres, frame)));
  }
  return cams;
}

}  // namespace vantage
