// Software rendering (no display, no GPU) of a coloured point cloud and,
// when a reconstruction is given, its camera frusta, for `vantage inspect
// --render` and the `preview.png` that `reconstruct` writes.
#pragma once

#include <opencv2/core.hpp>
#include <string>

#include "io/ply/ply_io.h"
#include "pipeline/model/reconstruction.h"

namespace vantage {

enum class RenderView {
  kTop,    // looking down the scene's "up" axis
  kFront,  // looking along the cameras' mean viewing direction
  kSide,   // at right angles to front and up
  kOrbit,  // several views around the up axis in one picture
};

struct RenderOptions {
  RenderView view = RenderView::kFront;  // where the virtual camera looks from
  int width = 1600;                      // picture size, px
  int height = 1200;
  bool draw_cameras = true;  // frusta of the registered images, if any
};

// "top|front|side|orbit" -> RenderView; throws InputError for another name.
RenderView ParseRenderView(const std::string& name);

// An 8-bit BGR picture. `reconstruction` may be null (a bare cloud).
cv::Mat RenderScene(const PointCloud& cloud,
                    const Reconstruction* reconstruction,
                    const RenderOptions& options);

// RenderScene, written as PNG through a temporary name and a rename;
// throws InputError naming the file when it cannot be written.
void WriteRenderPng(const PointCloud& cloud,
                    const Reconstruction* reconstruction,
                    const RenderOptions& options, const std::string& path);

}  // namespace vantage
