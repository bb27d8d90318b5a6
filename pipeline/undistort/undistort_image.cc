#include "pipeline/undistort/undistort_image.h"

#include <opencv2/imgproc.hpp>

#include "pipeline/undistort/tent_resize.h"
#include "pipeline/undistort/undistorted_camera.h"

namespace vantage {
namespace {

// Where cv::remap reads each pixel of the warped image (OpenCV's pixel
// centres are at integers, ours at +0.5). A pixel with no source between
// the source pixel centres is sent far outside, where remap's constant
// border makes it black.
void WarpMaps(const Camera& camera, const Camera& warped, cv::Mat* map_x,
              cv::Mat* map_y) {
  map_x->create(warped.height, warped.width, CV_32FC1);
  map_y->create(warped.height, warped.width, CV_32FC1);
  const double* k = warped.params.data();
  const double max_x = camera.width - 1, max_y = camera.height - 1;
  constexpr float kNoSource = -1000;
  for (int y = 0; y < warped.height; ++y) {
    float* mx = map_x->ptr<float>(y);
    float* my = map_y->ptr<float>(y);
    for (int x = 0; x < warped.width; ++x) {
      const double ray[3] = {(x + 0.5 - k[2]) / k[0], (y + 0.5 - k[3]) / k[1],
                             1.0};
      double pixel[2] = {0, 0};
      ProjectWithModel(camera.model, camera.params.data(), ray, pixel);
      const double sx = pixel[0] - 0.5, sy = pixel[1] - 0.5;
      const bool inside = sx >= 0 && sx <= max_x && sy >= 0 && sy <= max_y;
      mx[x] = inside ? static_cast<float>(sx) : kNoSource;
      my[x] = inside ? static_cast<float>(sy) : kNoSource;
    }
  }
}

}  // namespace

cv::Mat UndistortImage(const cv::Mat& image, const Camera& camera,
                       const Camera& pinhole) {
  CV_Assert(image.cols == camera.width && image.rows == camera.height);
  const Camera warped = ResizedPinhole(pinhole, camera.width, camera.height);
  cv::Mat map_x, map_y;
  WarpMaps(camera, warped, &map_x, &map_y);
  cv::Mat out;
  cv::remap(image, out, map_x, map_y, cv::INTER_LINEAR, cv::BORDER_CONSTANT,
            cv::Scalar::all(0));
  if (out.cols != pinhole.width || out.rows != pinhole.height) {
    out = TentResize(out, cv::Size(pinhole.width, pinhole.height));
  }
  return out;
}

}  // namespace vantage
