// Bilinear interpolation of an 8-bit image at a real-valued position, with
// the arithmetic of COLMAP 3.8's Bitmap::InterpolateBilinear, so that an
// image warped through it matches COLMAP's to the rounding:
//   - the position is used in double precision as given (no fixed-point
//     grid: cv::remap's 1/32 px steps put 0.01 % of warped values 2 grey
//     levels away from COLMAP's);
//   - COLMAP's bitmaps are stored bottom-up (FreeImage), and it interpolates
//     from the row below the position upwards; that order is kept, both for
//     the rounding of the weights and for its border rule: a position is
//     drawn when 0 <= x < width - 1 and 0 < y <= height - 1 (pixel centres
//     at integers), else it has no source;
//   - the result is stored as a float, then rounded half away from zero and
//     clamped to [0, 255] (BitmapColor<float>::Cast<uint8_t>).
#pragma once

#include <algorithm>
#include <array>
#include <cstddef>
#include <cstdint>
#include <opencv2/core.hpp>

namespace vantage {

class BilinearSampler {
 public:
  // `image` is CV_8UC1 or CV_8UC3 (shared, not copied).
  explicit BilinearSampler(const cv::Mat& image)
      : image_(image),
        data_(image.data),
        step_(image.step[0]),
        max_x_(image.cols - 1),
        max_y_(image.rows - 1) {}

  // Writes kChannels (= the image's channels) values at `x`, `y` (pixel
  // centres at integers) to `out` and returns true, or returns false (and
  // leaves `out`) where the position has no source.
  template <int kChannels>
  bool Sample(double x, double y, uint8_t* out) const {
    // Measured from the bottom row, as in a FreeImage bitmap. Exact: both
    // terms are multiples of y's last bit and the result is no larger.
    const double up = max_y_ - y;
    // Written so that NaN and far-away positions fail too, before any cast.
    if (!(x >= 0 && x < max_x_ && up >= 0 && up < max_y_)) return false;
    // Truncation is floor here: both are >= 0.
    const int x0 = static_cast<int>(x);
    const int up0 = static_cast<int>(up);
    const double dx = x - x0, dy = up - up0;
    const double dx_1 = 1 - dx, dy_1 = 1 - dy;
    // Row up0 from the bottom, then the one above it.
    const uint8_t* low = data_ + (max_y_ - up0) * step_ + x0 * kChannels;
    const uint8_t* high = low - step_;
    // All values read before any is written: `out` may alias anything.
    uint8_t values[kChannels];
    for (int c = 0; c < kChannels; ++c) {
      const double v0 =
          dx_1 * kLevels[low[c]] + dx * kLevels[low[c + kChannels]];
      const double v1 =
          dx_1 * kLevels[high[c]] + dx * kLevels[high[c + kChannels]];
      values[c] = RoundedByte(static_cast<float>(dy_1 * v0 + dy * v1));
    }
    std::copy(values, values + kChannels, out);
    return true;
  }

 private:
  // Grey levels as doubles from a table: cheaper than converting each byte
  // (a 3072 x 2048 colour image warps in 0.09 s instead of 0.125 s).
  static constexpr std::array<double, 256> kLevels = [] {
    std::array<double, 256> levels{};
    for (int i = 0; i < 256; ++i) levels[i] = i;
    return levels;
  }();

  // std::round(value) clamped to 255, for value >= 0, without a libm call.
  // value + 0.5 is exact in double for a float in [2^-29, 256) (at most 53
  // significant bits) and stays below 1 under 2^-29, so truncating it
  // rounds half away from zero.
  static uint8_t RoundedByte(float value) {
    return static_cast<uint8_t>(
        std::min(static_cast<int>(static_cast<double>(value) + 0.5), 255));
  }

  cv::Mat image_;  // keeps data_ alive
  const uint8_t* data_;
  size_t step_;
  int max_x_, max_y_;
};

}  // namespace vantage
