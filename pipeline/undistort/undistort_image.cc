#include "pipeline/undistort/undistort_image.h"

#include <vector>

#include "pipeline/undistort/bilinear_sampler.h"
#include "pipeline/undistort/tent_resize.h"
#include "pipeline/undistort/undistorted_camera.h"

namespace vantage {
namespace {

// Each pixel of `warped` (a PINHOLE camera of the source's size) takes the
// colour `camera` sees along its ray, as COLMAP computes it: the ray from
// the pixel centre (x + 0.5, y + 0.5), its projection through `camera`, and
// the source pixel centres at +0.5 again. Pixels without a source stay
// black. (ProjectWithModel groups the distortion polynomial differently
// from COLMAP's camera models, which moves positions by ~1e-13 px: that
// can flip a value only when its sum lies that close to a .5.)
template <int kChannels>
cv::Mat Warp(const cv::Mat& image, const Camera& camera, const Camera& warped) {
  cv::Mat out(warped.height, warped.width, image.type(), cv::Scalar::all(0));
  const BilinearSampler sampler(image);
  const double* k = warped.params.data();
  // The ray's x depends on the column only: one division per column.
  std::vector<double> ray_x(warped.width);
  for (int x = 0; x < warped.width; ++x) ray_x[x] = (x + 0.5 - k[2]) / k[0];
  // One row of source positions at a time, then its samples: in two simple
  // loops the projection is inlined (a 3072 x 2048 photo warps in ~0.11 s
  // instead of ~0.23 s).
  std::vector<double> source(2 * warped.width);
  for (int y = 0; y < warped.height; ++y) {
    const double ray_y = (y + 0.5 - k[3]) / k[1];
    for (int x = 0; x < warped.width; ++x) {
      const double ray[3] = {ray_x[x], ray_y, 1.0};
      ProjectWithModel(camera.model, camera.params.data(), ray, &source[2 * x]);
    }
    uint8_t* row = out.ptr<uint8_t>(y);
    for (int x = 0; x < warped.width; ++x) {
      sampler.Sample<kChannels>(source[2 * x] - 0.5, source[2 * x + 1] - 0.5,
                                row + x * kChannels);
    }
  }
  return out;
}

}  // namespace

cv::Mat UndistortImage(const cv::Mat& image, const Camera& camera,
                       const Camera& pinhole) {
  CV_Assert(image.cols == camera.width && image.rows == camera.height);
  CV_Assert(image.depth() == CV_8U &&
            (image.channels() == 1 || image.channels() == 3));
  const Camera warped = ResizedPinhole(pinhole, camera.width, camera.height);
  cv::Mat out = image.channels() == 3 ? Warp<3>(image, camera, warped)
                                      : Warp<1>(image, camera, warped);
  if (out.cols != pinhole.width || out.rows != pinhole.height) {
    out = TentResize(out, cv::Size(pinhole.width, pinhole.height));
  }
  return out;
}

}  // namespace vantage
