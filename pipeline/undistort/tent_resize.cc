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

// FreeImage's weights table (CWeightsTable), whose floating-point steps
// decide which sums round up: the centre as u / scale + 0.5 / scale, the
// weights scaled by the squeeze, then normalised unless they already sum
// to exactly 1.
std::vector<Taps> TentTaps(int out_size, int in_size) {
  const double scale = static_cast<double>(out_size) / in_size;
  // Shrinking, the tent covers one output pixel's footprint in the source.
  const double half_width = scale < 1 ? 1 / scale : 1.0;
  const double squeeze = scale < 1 ? scale : 1.0;
  const double offset = 0.5 / scale;
  std::vector<Taps> taps(out_size);
  for (int u = 0; u < out_size; ++u) {
    const double centre = u / scale + offset;  // in source pixels
    const int first = std::max(0, static_cast<int>(centre - half_width + 0.5));
    const int end =
        std::min(static_cast<int>(centre + half_width + 0.5), in_size);
    Taps& t = taps[u];
    t.first = first;
    double total = 0;
    for (int i = first; i < end; ++i) {
      const double d = std::abs(squeeze * (i + 0.5 - centre));
      const double w = squeeze * (d < 1 ? 1 - d : 0.0);
      t.weights.push_back(w);
      total += w;
    }
    if (total > 0 && total != 1) {
      for (double& w : t.weights) w /= total;
    }
  }
  return taps;
}

uint8_t Rounded(double value) {
  return static_cast<uint8_t>(
      std::clamp(static_cast<int>(value + 0.5), 0, 255));
}

// Each row resized to `out_cols` pixels. Every value is its taps' weighted
// sum in tap order, as FreeImage adds them.
template <int kChannels>
cv::Mat FilterAlongX(const cv::Mat& in, int out_cols) {
  const std::vector<Taps> taps = TentTaps(out_cols, in.cols);
  cv::Mat out(in.rows, out_cols, in.type());
  for (int y = 0; y < in.rows; ++y) {
    const uint8_t* src = in.ptr<uint8_t>(y);
    uint8_t* dst = out.ptr<uint8_t>(y);
    for (int x = 0; x < out_cols; ++x) {
      const Taps& t = taps[x];
      const uint8_t* s = src + t.first * kChannels;
      double sum[kChannels] = {};
      for (size_t k = 0; k < t.weights.size(); ++k) {
        for (int c = 0; c < kChannels; ++c) {
          sum[c] += t.weights[k] * s[k * kChannels + c];
        }
      }
      for (int c = 0; c < kChannels; ++c) {
        dst[x * kChannels + c] = Rounded(sum[c]);
      }
    }
  }
  return out;
}

// Each column resized to `out_rows` pixels. FreeImage stores rows
// bottom-up, so its taps and the order of their sum count from the bottom
// row: so do these. The sums run along whole rows (one accumulator per
// value), which keeps each value's order of addition.
cv::Mat FilterAlongY(const cv::Mat& in, int out_rows) {
  const std::vector<Taps> taps = TentTaps(out_rows, in.rows);
  cv::Mat out(out_rows, in.cols, in.type());
  const int values = in.cols * in.channels();
  std::vector<double> sum(values);
  for (int y = 0; y < out_rows; ++y) {
    const Taps& t = taps[out_rows - 1 - y];
    std::fill(sum.begin(), sum.end(), 0.0);
    for (size_t k = 0; k < t.weights.size(); ++k) {
      const uint8_t* src =
          in.ptr<uint8_t>(in.rows - 1 - t.first - static_cast<int>(k));
      const double w = t.weights[k];
      for (int j = 0; j < values; ++j) sum[j] += w * src[j];
    }
    uint8_t* dst = out.ptr<uint8_t>(y);
    for (int j = 0; j < values; ++j) dst[j] = Rounded(sum[j]);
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
    if (!along_x && target != out.rows) {
      out = FilterAlongY(out, target);
    } else if (along_x && target != out.cols) {
      out = out.channels() == 3 ? FilterAlongX<3>(out, target)
                                : FilterAlongX<1>(out, target);
    }
  }
  return out.data == image.data ? image.clone() : out;
}

}  // namespace vantage
