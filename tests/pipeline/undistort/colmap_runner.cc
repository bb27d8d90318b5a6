#include "tests/pipeline/undistort/colmap_runner.h"

#include <gtest/gtest.h>
#include <unistd.h>

#include <cstdlib>
#include <opencv2/imgcodecs.hpp>
#include <sstream>

namespace vantage::testing {

namespace fs = std::filesystem;

namespace {

bool Run(const std::string& command) {
  const int status = std::system((command + " > /dev/null 2>&1").c_str());
  if (status != 0) ADD_FAILURE() << "failed: " << command;
  return status == 0;
}

}  // namespace

bool ColmapInstalled() {
  const char* path = std::getenv("PATH");
  std::istringstream dirs(path ? path : "");
  for (std::string dir; std::getline(dirs, dir, ':');) {
    if (access((fs::path(dir) / "colmap").c_str(), X_OK) == 0) return true;
  }
  return false;
}

bool RunColmapUndistorter(const fs::path& images, const fs::path& model,
                          const fs::path& out, const std::string& options) {
  fs::create_directories(out / "txt");
  return Run("colmap image_undistorter --image_path '" + images.string() +
             "' --input_path '" + model.string() + "' --output_path '" +
             out.string() + "' --output_type COLMAP " + options) &&
         Run("colmap model_converter --input_path '" +
             (out / "sparse").string() + "' --output_path '" +
             (out / "txt").string() + "' --output_type TXT");
}

void ExpectSameCameras(const Reconstruction& ours,
                       const Reconstruction& colmap) {
  for (const auto& [id, camera] : ours.cameras()) {
    ASSERT_TRUE(colmap.cameras().count(id)) << "camera " << id;
    const Camera& other = colmap.camera(id);
    EXPECT_EQ(camera.model, other.model);
    EXPECT_EQ(camera.width, other.width);
    EXPECT_EQ(camera.height, other.height);
    ASSERT_EQ(camera.params.size(), other.params.size());
    for (size_t i = 0; i < camera.params.size(); ++i) {
      EXPECT_NEAR(camera.params[i], other.params[i],
                  1e-12 * std::abs(other.params[i]))
          << "camera " << id << " parameter " << i;
    }
  }
}

ImageDifference CompareImages(const fs::path& a, const fs::path& b) {
  ImageDifference d;
  const cv::Mat x = cv::imread(a.string(), cv::IMREAD_COLOR);
  const cv::Mat y = cv::imread(b.string(), cv::IMREAD_COLOR);
  if (x.empty() || y.empty() || x.size() != y.size()) {
    ADD_FAILURE() << a << " and " << b << " cannot be compared";
    return d;
  }
  double sum = 0;
  size_t differing = 0, above = 0;
  for (int r = 0; r < x.rows; ++r) {
    for (int c = 0; c < x.cols; ++c) {
      const cv::Vec3b p = x.at<cv::Vec3b>(r, c), q = y.at<cv::Vec3b>(r, c);
      if (p == cv::Vec3b(0, 0, 0) || q == cv::Vec3b(0, 0, 0)) continue;
      for (int k = 0; k < 3; ++k) {
        const int diff = std::abs(p[k] - q[k]);
        sum += diff;
        differing += diff > 0;
        above += diff > 1;
        d.max = std::max(d.max, diff);
        ++d.compared;
      }
    }
  }
  if (d.compared > 0) {
    d.mean = sum / d.compared;
    d.share_differing = static_cast<double>(differing) / d.compared;
    d.share_above_1 = static_cast<double>(above) / d.compared;
  }
  return d;
}

}  // namespace vantage::testing
