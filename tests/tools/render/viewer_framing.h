// The HTML viewer in headless Chromium, for the tests: finding Chromium,
// taking a screenshot of a page (viewer_check.js), and measuring how the
// screenshot frames the cloud.
#pragma once

#include <gtest/gtest.h>

#include <filesystem>
#include <nlohmann/json.hpp>
#include <opencv2/core.hpp>
#include <string>

namespace vantage::testing {

// Chromium on PATH (Debian's `chromium`), or empty.
std::string FindChromium();

// Opens `page` in headless Chromium (viewer_check.js) and writes its
// screenshot to `shot`, and, given `reset_shot`, one taken after turning
// the view and pressing "reset view"; returns the script's JSON report
// ({"ready", "errors"}), or adds a failure and returns null.
nlohmann::json ShootViewer(const std::string& chromium,
                           const std::filesystem::path& page,
                           const std::filesystem::path& shot,
                           const std::filesystem::path& reset_shot = {});

struct ScreenFraming {
  double dense_share = 0;  // of the picture's cells
  double centroid_x = 0;   // of the dense cells, share of the width
  double centroid_y = 0;   // share of the height
};

// How a screenshot frames the cloud: the picture is cut into square cells
// of 40 px; a cell belongs to the cloud's dense part when at least a
// quarter of its pixels are drawn (not `background`), about what a 3 px
// point every 6 px gives, where stray points and far sparse structure fill
// far less. Frusta (red) do not count.
ScreenFraming MeasureFraming(const cv::Mat& picture,
                             const cv::Vec3b& background);

// The viewer's opening view frames the dense part as the PNG render does:
// it covers at least `min_share` of the picture, its centroid within a
// tenth of the picture's width and height of the middle. Prints the
// figures.
void ExpectFramedOnTheDensePart(const std::string& what, const cv::Mat& shot,
                                double min_share);

}  // namespace vantage::testing
