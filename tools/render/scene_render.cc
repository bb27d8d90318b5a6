#include "tools/render/scene_render.h"

#include <algorithm>
#include <cmath>
#include <limits>
#include <opencv2/imgproc.hpp>
#include <vector>

#include "io/ply/camera_frusta.h"
#include "pipeline/base/error.h"
#include "tools/render/height_colour.h"
#include "tools/render/png_file.h"
#include "tools/render/render_view.h"
#include "tools/render/scene_frame.h"
#include "tools/render/surface_fill.h"

namespace vantage {
namespace {

// Dark grey: coloured points and red frusta both stand out on it, and it
// reads in light and dark page themes.
const cv::Vec3b kBackground(32, 30, 28);
const cv::Scalar kFrustumColour(0, 0, 255);  // BGR red
const cv::Scalar kLabelColour(200, 200, 200);
// Far points are darkened by up to this share, a cheap depth cue.
constexpr float kDepthShade = 0.3f;
// Splats are at most this many pixels wide per 600 px of tile.
constexpr int kMaxSplatPer600 = 3;
constexpr int kOccupancyCell = 8;  // px, for the density estimate

struct Projected {
  int x, y;
  float depth;
};

// Splats are this share of the point spacing: the gaps between them are
// closed by the surface fill, which interpolates colours smoothly where
// wide square splats would look blocky.
constexpr double kSplatOfSpacing = 0.6;
// The finest fill scale closes gaps up to twice this many point spacings
// wide (see surface_fill.h), coarser scales sparser regions, up to
// kMaxFillPer600 pixels per 600 px of tile at the coarsest: wider gaps are
// real (sky, the space between buildings) and stay background.
constexpr double kFillOfSpacing = 2.5;
constexpr int kMaxFillPer600 = 24;
// Points the finest window must hold to count as surface: at the typical
// spacing it holds about (2 * 2.5 + 1)^2 = 36, so this accepts regions up
// to about twice sparser, and coarser scales take the rest.
constexpr int kFillMinPoints = 10;
constexpr double kNoFillSpacing = 1.2;  // px
// Pull-push blends only samples within this share of the scene's depth
// range of the nearest one.
constexpr float kFillDepthTolerance = 0.03f;

// Typical distance in pixels between neighbouring projected points, from
// how many points land in each occupied cell (points s pixels apart put
// (cell / s)^2 in a cell).
double PointSpacingPx(const std::vector<Projected>& projected,
                      const cv::Rect& tile) {
  const int cols = tile.width / kOccupancyCell + 1;
  const int rows = tile.height / kOccupancyCell + 1;
  std::vector<uint32_t> cells(static_cast<size_t>(cols) * rows, 0);
  size_t occupied = 0, inside = 0;
  for (const Projected& p : projected) {
    if (!tile.contains(cv::Point(p.x, p.y))) continue;
    ++inside;
    uint32_t& c =
        cells[static_cast<size_t>((p.y - tile.y) / kOccupancyCell) * cols +
              (p.x - tile.x) / kOccupancyCell];
    if (c++ == 0) ++occupied;
  }
  if (occupied == 0) return 1;
  const double per_cell = static_cast<double>(inside) / occupied;
  return kOccupancyCell / std::sqrt(per_cell);
}

// The splats of the points seen by `cam`, z-buffered into `picture` and
// `depth` (CV_32F, +inf where empty), then the gaps between them filled.
void DrawPoints(const PointCloud& cloud, const SceneFrame& frame,
                const ViewCamera& cam, cv::Mat* picture, cv::Mat* depth) {
  const size_t n = cloud.xyz.size();
  if (n == 0) return;
  const Eigen::Vector3f centre = cam.centre.cast<float>();
  const Eigen::Vector3f sx =
      (cam.pixels_per_unit * cam.screen_right).cast<float>();
  const Eigen::Vector3f sy =
      (cam.pixels_per_unit * cam.screen_down).cast<float>();
  const Eigen::Vector3f look = cam.look.cast<float>();
  const float ox = cam.tile.x + 0.5f * cam.tile.width;
  const float oy = cam.tile.y + 0.5f * cam.tile.height;
  std::vector<Projected> projected(n);
  for (size_t i = 0; i < n; ++i) {
    const Eigen::Vector3f d = cloud.xyz[i] - centre;
    const float x = ox + d.dot(sx), y = oy + d.dot(sy);
    // Non-finite and far-off points land outside every tile.
    const bool ok = std::isfinite(x) && std::isfinite(y) &&
                    std::abs(x) < 1e8f && std::abs(y) < 1e8f;
    projected[i] = {ok ? static_cast<int>(std::floor(x)) : -1,
                    ok ? static_cast<int>(std::floor(y)) : -1, d.dot(look)};
  }
  const cv::Rect& t = cam.tile;
  const double spacing = PointSpacingPx(projected, t);
  const int tile_side = std::min(t.width, t.height);
  const int splat_cap =
      std::max(kMaxSplatPer600, kMaxSplatPer600 * tile_side / 600);
  const int splat = std::clamp(
      static_cast<int>(std::lround(kSplatOfSpacing * spacing)), 1, splat_cap);
  const int lo = -(splat - 1) / 2, hi = splat / 2;

  // Depth and height ranges for shading, from an even sample.
  const size_t stride = std::max<size_t>(1, n / 100'000);
  std::vector<double> depths, heights;
  for (size_t i = 0; i < n; i += stride) {
    depths.push_back(projected[i].depth);
    heights.push_back(
        (cloud.xyz[i].cast<double>() - frame.centre).dot(frame.up));
  }
  const float d_lo = static_cast<float>(Quantile(depths, 0.02));
  const float d_span =
      std::max(1e-12f, static_cast<float>(Quantile(depths, 0.98)) - d_lo);
  const float h_lo = static_cast<float>(Quantile(heights, 0.02));
  const float h_span =
      std::max(1e-12f, static_cast<float>(Quantile(heights, 0.98)) - h_lo);
  const Eigen::Vector3f up = frame.up.cast<float>();
  const Eigen::Vector3f scene_centre = frame.centre.cast<float>();
  const bool has_colour = cloud.rgb.size() == n;

  cv::Mat centres = cv::Mat::zeros(t.size(), CV_8U);
  for (size_t i = 0; i < n; ++i) {
    const Projected& p = projected[i];
    if (p.x + hi < t.x || p.x + lo >= t.x + t.width || p.y + hi < t.y ||
        p.y + lo >= t.y + t.height) {
      continue;
    }
    if (t.contains(cv::Point(p.x, p.y))) {
      centres.at<uchar>(p.y - t.y, p.x - t.x) = 255;
    }
    cv::Vec3b colour;
    if (has_colour) {
      colour = {cloud.rgb[i][2], cloud.rgb[i][1], cloud.rgb[i][0]};
    } else {
      colour =
          HeightColour(((cloud.xyz[i] - scene_centre).dot(up) - h_lo) / h_span);
    }
    const float shade =
        1.f - kDepthShade * std::clamp((p.depth - d_lo) / d_span, 0.f, 1.f);
    colour = {static_cast<uchar>(colour[0] * shade),
              static_cast<uchar>(colour[1] * shade),
              static_cast<uchar>(colour[2] * shade)};
    const int y0 = std::max(t.y, p.y + lo),
              y1 = std::min(t.y + t.height - 1, p.y + hi);
    const int x0 = std::max(t.x, p.x + lo),
              x1 = std::min(t.x + t.width - 1, p.x + hi);
    for (int y = y0; y <= y1; ++y) {
      float* z = depth->ptr<float>(y);
      cv::Vec3b* row = picture->ptr<cv::Vec3b>(y);
      for (int x = x0; x <= x1; ++x) {
        if (p.depth < z[x]) {
          z[x] = p.depth;
          row[x] = colour;
        }
      }
    }
  }

  SurfaceFillOptions fill;
  fill.radius_px =
      std::max(1, static_cast<int>(std::lround(kFillOfSpacing * spacing)));
  fill.min_points_in_window = kFillMinPoints;
  // Scales while the coarsest radius stays within the cap.
  const int max_radius = std::max(2, kMaxFillPer600 * tile_side / 600);
  fill.scales = 1;
  while (fill.scales < 4 && (fill.radius_px << fill.scales) <= max_radius) {
    ++fill.scales;
  }
  fill.depth_tolerance = kFillDepthTolerance * d_span;
  // At a point or more per pixel the splats leave no gaps worth the fill's
  // cost (a 1M-point cloud in a 1600x1200 picture).
  if (spacing <= kNoFillSpacing) return;
  cv::Mat tile_picture = (*picture)(t), tile_depth = (*depth)(t);
  FillSurfaceGaps(centres, fill, &tile_picture, &tile_depth);
}

// Frusta on top of the points (they are few and what the eye looks for);
// cameras without an image size (BAL) are drawn as dots at their centres.
void DrawCameras(const Reconstruction& reconstruction, const ViewCamera& cam,
                 int thickness, cv::Mat* picture) {
  cv::Mat tile = (*picture)(cam.tile);
  const cv::Point2d offset(cam.tile.x, cam.tile.y);
  // Sub-pixel anti-aliased lines: OpenCV takes fixed-point coordinates.
  constexpr int kShift = 4;
  auto point = [&](const Eigen::Vector3f& world) {
    const Eigen::Vector2d px = cam.Project(world.cast<double>());
    return cv::Point(static_cast<int>(std::lround((px.x() - offset.x) * 16)),
                     static_cast<int>(std::lround((px.y() - offset.y) * 16)));
  };
  ColouredMesh mesh;
  try {
    mesh = CameraFrustaMesh(reconstruction, DefaultFrustumSize(reconstruction));
  } catch (const InputError&) {
    for (const Image* image : RegisteredImagesOf(&reconstruction)) {
      cv::circle(tile, point(image->pose.Center().cast<float>()),
                 (thickness + 2) << kShift, kFrustumColour, cv::FILLED,
                 cv::LINE_AA, kShift);
    }
    return;
  }
  for (size_t f = 0; f + 4 < mesh.vertices.size(); f += 5) {
    cv::Point v[5];
    for (int k = 0; k < 5; ++k) v[k] = point(mesh.vertices[f + k]);
    for (int k = 1; k <= 4; ++k) {
      cv::line(tile, v[0], v[k], kFrustumColour, thickness, cv::LINE_AA,
               kShift);
      cv::line(tile, v[k], v[k % 4 + 1], kFrustumColour, thickness, cv::LINE_AA,
               kShift);
    }
  }
}

void DrawLabel(const std::string& text, const cv::Rect& tile,
               cv::Mat* picture) {
  const double scale =
      std::max(0.4, std::min(tile.width, tile.height) / 1000.0);
  const int thickness = scale > 0.9 ? 2 : 1;
  int baseline = 0;
  const cv::Size size = cv::getTextSize(text, cv::FONT_HERSHEY_SIMPLEX, scale,
                                        thickness, &baseline);
  const cv::Point at(tile.x + size.height, tile.y + tile.height - size.height);
  cv::putText(*picture, text, at, cv::FONT_HERSHEY_SIMPLEX, scale, kLabelColour,
              thickness, cv::LINE_AA);
}

}  // namespace

RenderView ParseRenderView(const std::string& name) {
  if (name == "top") return RenderView::kTop;
  if (name == "front") return RenderView::kFront;
  if (name == "side") return RenderView::kSide;
  if (name == "orbit") return RenderView::kOrbit;
  throw InputError("--view: expected top, front, side or orbit, got '" + name +
                   "'");
}

cv::Mat RenderScene(const PointCloud& cloud,
                    const Reconstruction* reconstruction,
                    const RenderOptions& options) {
  if (options.width < 16 || options.height < 16 || options.width > 16384 ||
      options.height > 16384) {
    throw InputError(
        "picture size must be between 16x16 and 16384x16384, "
        "got " +
        std::to_string(options.width) + "x" + std::to_string(options.height));
  }
  cv::Mat picture(options.height, options.width, CV_8UC3,
                  cv::Scalar(kBackground[0], kBackground[1], kBackground[2]));
  cv::Mat depth(options.height, options.width, CV_32F,
                cv::Scalar(std::numeric_limits<float>::infinity()));
  const SceneFrame frame = ComputeSceneFrame(cloud, reconstruction);
  const std::vector<ViewCamera> cams =
      MakeViewCameras(cloud, reconstruction, frame, options);
  const int thickness = std::max(
      1, static_cast<int>(std::lround(
             std::min(cams[0].tile.width, cams[0].tile.height) / 500.0)));
  const size_t num_cameras =
      options.draw_cameras ? RegisteredImagesOf(reconstruction).size() : 0;
  for (const ViewCamera& cam : cams) {
    DrawPoints(cloud, frame, cam, &picture, &depth);
    if (num_cameras > 0) {
      DrawCameras(*reconstruction, cam, thickness, &picture);
    }
    std::string label =
        cam.label + ", " + std::to_string(cloud.xyz.size()) + " points";
    if (num_cameras > 0)
      label += ", " + std::to_string(num_cameras) + " cameras";
    DrawLabel(label, cam.tile, &picture);
  }
  if (cams.size() > 1) {  // tile borders
    const cv::Scalar line(70, 70, 70);
    cv::line(picture, {options.width / 2, 0},
             {options.width / 2, options.height}, line, 1);
    cv::line(picture, {0, options.height / 2},
             {options.width, options.height / 2}, line, 1);
  }
  return picture;
}

void WriteRenderPng(const PointCloud& cloud,
                    const Reconstruction* reconstruction,
                    const RenderOptions& options, const std::string& path) {
  cv::Mat picture;
  try {
    picture = RenderScene(cloud, reconstruction, options);
  } catch (const InputError& e) {
    throw InputError(path + ": " + e.what());
  }
  WritePngAtomically(picture, path);
}

}  // namespace vantage
