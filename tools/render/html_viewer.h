// One self-contained HTML file that shows a cloud and its cameras in 3D in
// any browser, offline: three.js (from the npm registry, bundled at build
// time) and the data are inlined; orbit, zoom, point size, colour on/off.
#pragma once

#include <cstddef>
#include <string>

#include "io/ply/ply_io.h"
#include "pipeline/model/reconstruction.h"

namespace vantage {

struct HtmlViewerOptions {
  std::string title = "Vantage";  // shown in the page and its <title>
  size_t max_points = 2'000'000;  // above this, an even subsample is shown
};

struct HtmlViewerResult {
  size_t points_total = 0;
  size_t points_shown = 0;  // < total when subsampled (the page says so)
};

// True when this binary was built with the viewer bundle (npm was there).
bool HtmlViewerAvailable();

// `reconstruction` may be null. Written through a temporary name and a
// rename; throws InputError naming the file when it cannot be written, or
// when the binary was built without the viewer.
HtmlViewerResult WriteHtmlViewer(const PointCloud& cloud,
                                 const Reconstruction* reconstruction,
                                 const std::string& path,
                                 const HtmlViewerOptions& options);

}  // namespace vantage
