// Resizing of 8-bit images with a tent (linear) filter in two separable
// passes, each rounded to 8 bits: the filter FreeImage 3.18's
// FILTER_BILINEAR rescale uses, which COLMAP 3.8 applies after warping an
// image at the source resolution (Bitmap::Rescale), with its arithmetic, so
// that the results match to the byte. Enlarging, it is bilinear
// interpolation between pixel centres; shrinking, the tent widens to the
// footprint of one output pixel, so that every source pixel contributes
// (no aliasing, unlike interpolation). Pixel centres sit at +0.5 on both
// sides; weights are renormalised where the tent overhangs the border.
#pragma once

#include <opencv2/core.hpp>

namespace vantage {

// `image` is CV_8UC1 or CV_8UC3; returns a copy when the size is the same.
cv::Mat TentResize(const cv::Mat& image, cv::Size size);

}  // namespace vantage
