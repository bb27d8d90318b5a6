#include "tests/tools/render/viewer_framing.h"

#include <unistd.h>

#include <cstdio>
#include <cstdlib>
#include <iostream>
#include <sstream>

#include "tests/tools/render/render_test_util.h"

namespace vantage::testing {

namespace fs = std::filesystem;

std::string FindChromium() {
  const char* path = std::getenv("PATH");
  std::istringstream dirs(path ? path : "");
  for (std::string dir; std::getline(dirs, dir, ':');) {
    for (const char* name : {"chromium", "chromium-browser"}) {
      const fs::path candidate = fs::path(dir) / name;
      if (access(candidate.c_str(), X_OK) == 0) return candidate.string();
    }
  }
  return "";
}

nlohmann::json ShootViewer(const std::string& chromium, const fs::path& page,
                           const fs::path& shot, const fs::path& reset_shot) {
  const fs::path modules = fs::path(VANTAGE_VIEWER_BUILD) / "node_modules";
  if (!fs::exists(modules / "playwright-core")) {
    ADD_FAILURE() << "no playwright-core in " << modules;
    return nullptr;
  }
  const std::string command =
      "NODE_PATH='" + modules.string() + "' '" + VANTAGE_NODE + "' '" +
      VANTAGE_VIEWER_CHECK + "' '" + chromium + "' '" + page.string() + "' '" +
      shot.string() + "'" +
      (reset_shot.empty() ? std::string() : " '" + reset_shot.string() + "'") +
      " 2>&1";
  FILE* pipe = popen(command.c_str(), "r");
  if (pipe == nullptr) {
    ADD_FAILURE() << "cannot run " << command;
    return nullptr;
  }
  std::string output;
  char buffer[4096];
  while (fgets(buffer, sizeof buffer, pipe)) output += buffer;
  pclose(pipe);
  const size_t line = output.rfind("{\"ready\"");
  if (line == std::string::npos) {
    ADD_FAILURE() << output;
    return nullptr;
  }
  return nlohmann::json::parse(output.substr(line));
}

// See MeasureFraming in the header for the principle.
constexpr int kFramingCellPx = 40;
constexpr double kDenseCellFill = 0.25;

ScreenFraming MeasureFraming(const cv::Mat& picture,
                             const cv::Vec3b& background) {
  ScreenFraming f;
  const int nx = picture.cols / kFramingCellPx;
  const int ny = picture.rows / kFramingCellPx;
  int dense = 0;
  for (int cy = 0; cy < ny; ++cy) {
    for (int cx = 0; cx < nx; ++cx) {
      const cv::Rect cell(cx * kFramingCellPx, cy * kFramingCellPx,
                          kFramingCellPx, kFramingCellPx);
      const cv::Mat part = picture(cell);
      int drawn = 0;
      for (int y = 0; y < part.rows; ++y) {
        for (int x = 0; x < part.cols; ++x) {
          const cv::Vec3b p = part.at<cv::Vec3b>(y, x);
          if (IsRed(p)) continue;
          for (int c = 0; c < 3; ++c) {
            if (std::abs(p[c] - background[c]) > 12) {
              ++drawn;
              break;
            }
          }
        }
      }
      if (drawn < kDenseCellFill * cell.area()) continue;
      ++dense;
      f.centroid_x += (cx + 0.5) / nx;
      f.centroid_y += (cy + 0.5) / ny;
    }
  }
  f.dense_share = static_cast<double>(dense) / (nx * ny);
  if (dense > 0) {
    f.centroid_x /= dense;
    f.centroid_y /= dense;
  }
  return f;
}

void ExpectFramedOnTheDensePart(const std::string& what, const cv::Mat& shot,
                                double min_share) {
  const ScreenFraming f = MeasureFraming(shot, cv::Vec3b(0x20, 0x1e, 0x1c));
  std::cout << what << ": dense part covers " << 100 * f.dense_share
            << " % of the view, centroid at (" << f.centroid_x << ", "
            << f.centroid_y << ") of the width and height\n";
  EXPECT_GE(f.dense_share, min_share) << what;
  EXPECT_NEAR(f.centroid_x, 0.5, 0.1) << what;
  EXPECT_NEAR(f.centroid_y, 0.5, 0.1) << what;
}

}  // namespace vantage::testing
