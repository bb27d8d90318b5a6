// Drawing an undistorted image, the way COLMAP 3.8's image_undistorter
// draws it (WarpImageBetweenCameras), so that its images and ours agree to
// a grey level: the image is warped at the source resolution, with the
// undistorted camera resized to that resolution, by bilinear interpolation
// in double precision (bilinear_sampler.h, COLMAP's
// Bitmap::InterpolateBilinear), then resized to the undistorted camera's
// size by a tent filter (tent_resize.h; COLMAP's FreeImage rescale).
// Warping at the source resolution first keeps the interpolation from
// aliasing when the undistorted frame is smaller.
#pragma once

#include <opencv2/core.hpp>

#include "pipeline/model/types.h"

namespace vantage {

// `image` (CV_8UC1 or CV_8UC3, camera.width x camera.height) taken with
// `camera`, drawn with `pinhole` (from UndistortedCamera). Pixels whose
// source falls outside the span of the source pixel centres are black.
cv::Mat UndistortImage(const cv::Mat& image, const Camera& camera,
                       const Camera& pinhole);

}  // namespace vantage
