#include "pipeline/undistort/tent_resize.h"

#include <algorithm>
#include <cmath>
#include <vector>

namespace vantage {
namespace {

// The source pixels [first, first + weights.size()) that make one output
// pixel, and their weights (summing to 1).
struct Taps {
  int first = 0;
  std::vector<double> weights;
};

std::vector<Taps> TentTaps(int out_size, int in_size) {
  const double scale = static_cast<double>(out_size) / in_size;
  // Shrinking, the tent covers one output pixel's footprint in the source.
  const double half_width = scale < 1 ? 1 / scale : 1.0;
  const double squeeze = scale < 1 ? scale : 1.0;
  std::vector<Taps> taps(out_size);
  for (int u = 0; u < out_size; ++u) {
    const double centre = (u + 0.5) / scale;  // in source pixels
    const int first = std::max(0, static_cast<int>(centre - half_width + 0.5));
    const int end =
        std::min(static_cast<int>(centre + half_width + 0.5), in_size);
    Taps& t = taps[u];
    t.first = first;
    double total = 0;
    for (int i = first; i < end; ++i) {
      const double w =
          std::max(0.0, 1 - std::abs(squeeze * (i + 0.5 - centre)));
      t.weights.push_back(w);
      total += w;
    }
    if (total > 0) {
      for (double& w : t.weights) w /= total;
    }
  }
  return taps;
}

uint8_t Rounded(double value) {
  return static_cast<uint8_t>(
      std::clamp(static_cast<int>(value + 0.5), 0, 255));
}

// One pass along x (along_x) or y, into a new image of `out_len` pixels on
// that axis.
cv::Mat FilterAxis(const cv::Mat& in, int out_len, bool along_x) {
  const int channels = in.channels();
  const std::vector<Taps> taps = TentTaps(out_len, along_x ? in.cols : in.rows);
  cv::Mat out(along_x ? in.rows : out_len, along_x ? out_len : in.cols,
              in.type());
  for (int y = 0; y < out.rows; ++y) {
    uint8_t* dst = out.ptr<uint8_t>(y);
    for (int x = 0; x < out.cols; ++x) {
      const Taps& t = taps[along_x ? x : y];
      for (int c = 0; c < channels; ++c) {
        double sum = 0;
        for (size_t k = 0; k < t.weights.size(); ++k) {
          const int i = t.first + static_cast<int>(k);
          const uint8_t v = along_x ? in.ptr<uint8_t>(y)[i * channels + c]
                                    : in.ptr<uint8_t>(i)[x * channels + c];
          sum += t.weights[k] * v;
        }
        dst[x * channels + c] = Rounded(sum);
      }
    }
  }
  return out;
}

}  // namespace

cv::Mat TentResize(const cv::Mat& image, cv::Size size) {
  CV_Assert(image.depth() == CV_8U &&
            (image.channels() == 1 || image.channels() == 3));
  CV_Assert(size.width > 0 && size.height > 0);
  cv::Mat out = image;
  // FreeImage's order (the result depends on it through the rounding
  // between the passes): along x first unless the image widens.
  const bool x_first = size.width <= image.cols;
  for (int pass = 0; pass < 2; ++pass) {
    const bool along_x = (pass == 0) == x_first;
    const int target = along_x ? size.width : size.height;
    if (target != (along_x ? out.cols : out.rows)) {
      out = FilterAxis(out, target, along_x);
    }
  }
  return out.data == image.data ? image.clone() : out;
}

}  // namespace vantage
