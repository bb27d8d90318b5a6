// The tent-filter resize that follows the warp (FreeImage's bilinear
// rescale, as COLMAP uses it): interpolation when enlarging, a filter over
// each output pixel's footprint when shrinking; and, where FreeImage 3.18
// is installed (libfreeimage3, which colmap brings), the same bytes as its
// FreeImage_Rescale.
#include "pipeline/undistort/tent_resize.h"

#include <dlfcn.h>
#include <gtest/gtest.h>

#include <cmath>

namespace vantage {
namespace {

TEST(TentResize, KeepsAConstantImageConstant) {
  const cv::Mat grey(37, 53, CV_8UC3, cv::Scalar(17, 130, 250));
  for (const cv::Size size : {cv::Size(80, 61), cv::Size(20, 15),
                              cv::Size(53, 90), cv::Size(53, 37)}) {
    const cv::Mat out = TentResize(grey, size);
    ASSERT_EQ(out.size(), size);
    EXPECT_EQ(cv::norm(out, cv::Mat(size, CV_8UC3, cv::Scalar(17, 130, 250)),
                       cv::NORM_INF),
              0);
  }
}

// Enlarging a ramp gives the ramp at the new pixel centres: linear
// interpolation between the old ones (clamped at the ends).
TEST(TentResize, EnlargingInterpolatesLinearlyBetweenPixelCentres) {
  cv::Mat ramp(1, 50, CV_8UC1);
  for (int x = 0; x < 50; ++x) ramp.at<uint8_t>(0, x) = 4 * x;
  const cv::Mat out = TentResize(ramp, cv::Size(75, 1));
  for (int u = 2; u < 72; ++u) {
    const double source = (u + 0.5) * 50 / 75 - 0.5;  // in old pixels
    EXPECT_NEAR(out.at<uint8_t>(0, u), 4 * source, 0.5 + 1e-9) << u;
  }
}

// Halving a one-pixel checkerboard gives mid-grey everywhere: every source
// pixel counts, where sampling would alias to black or white.
TEST(TentResize, ShrinkingAveragesInsteadOfAliasing) {
  cv::Mat board(40, 40, CV_8UC1);
  for (int y = 0; y < 40; ++y) {
    for (int x = 0; x < 40; ++x) board.at<uint8_t>(y, x) = (x + y) % 2 * 255;
  }
  const cv::Mat out = TentResize(board, cv::Size(20, 20));
  for (int y = 1; y < 19; ++y) {
    for (int x = 1; x < 19; ++x) {
      EXPECT_NEAR(out.at<uint8_t>(y, x), 127.5, 1) << x << "," << y;
    }
  }
}

// FreeImage's C API, loaded at run time so that the build does not need it.
class FreeImage {
 public:
  FreeImage() : library_(dlopen("libfreeimage.so.3", RTLD_NOW)) {
    if (!library_) return;
    from_raw_ = reinterpret_cast<FromRaw>(
        dlsym(library_, "FreeImage_ConvertFromRawBits"));
    to_raw_ =
        reinterpret_cast<ToRaw>(dlsym(library_, "FreeImage_ConvertToRawBits"));
    rescale_ = reinterpret_cast<Rescale>(dlsym(library_, "FreeImage_Rescale"));
    unload_ = reinterpret_cast<Unload>(dlsym(library_, "FreeImage_Unload"));
  }
  ~FreeImage() {
    if (library_) dlclose(library_);
  }
  bool loaded() const {
    return library_ && from_raw_ && to_raw_ && rescale_ && unload_;
  }

  // FreeImage_Rescale(FILTER_BILINEAR) of a CV_8UC1 or CV_8UC3 image.
  cv::Mat Resize(const cv::Mat& image, cv::Size size) const {
    const int bpp = 8 * image.channels();
    // 24-bit masks as FreeImage defines them on little-endian machines.
    constexpr unsigned kRed = 0xFF0000, kGreen = 0xFF00, kBlue = 0xFF;
    constexpr int kBilinear = 2, kTopDown = 1;
    cv::Mat in = image.clone();
    void* bitmap =
        from_raw_(in.data, in.cols, in.rows, static_cast<int>(in.step[0]), bpp,
                  kRed, kGreen, kBlue, kTopDown);
    void* resized = rescale_(bitmap, size.width, size.height, kBilinear);
    cv::Mat out(size, image.type());
    to_raw_(out.data, resized, static_cast<int>(out.step[0]), bpp, kRed, kGreen,
            kBlue, kTopDown);
    unload_(resized);
    unload_(bitmap);
    return out;
  }

 private:
  using FromRaw = void* (*)(uint8_t*, int, int, int, unsigned, unsigned,
                            unsigned, unsigned, int);
  using ToRaw = void (*)(uint8_t*, void*, int, unsigned, unsigned, unsigned,
                         unsigned, int);
  using Rescale = void* (*)(void*, int, int, int);
  using Unload = void (*)(void*);
  void* library_;
  FromRaw from_raw_ = nullptr;
  ToRaw to_raw_ = nullptr;
  Rescale rescale_ = nullptr;
  Unload unload_ = nullptr;
};

// Byte for byte: which sums land on the other side of a .5 depends on
// FreeImage's floating-point steps (its centres, weights, normalisation,
// bottom-up rows, pass order), so any departure from them shows here.
TEST(TentResize, GivesFreeImagesBytes) {
  const FreeImage freeimage;
  if (!freeimage.loaded()) {
    GTEST_SKIP() << "libfreeimage.so.3 not found (apt-get install "
                    "libfreeimage3): not compared with FreeImage_Rescale";
  }
  cv::Mat colour(61, 97, CV_8UC3);
  cv::RNG rng(3);
  rng.fill(colour, cv::RNG::UNIFORM, 0, 256);
  cv::Mat grey;
  cv::extractChannel(colour, grey, 1);
  for (const cv::Mat& image : {colour, grey}) {
    for (const cv::Size size :
         {cv::Size(96, 60), cv::Size(131, 89), cv::Size(32, 20),
          cv::Size(150, 40), cv::Size(50, 61), cv::Size(97, 150),
          cv::Size(211, 61)}) {
      SCOPED_TRACE(testing::Message() << image.channels() << " channels, "
                                      << size.width << " x " << size.height);
      const cv::Mat ours = TentResize(image, size);
      const cv::Mat theirs = freeimage.Resize(image, size);
      EXPECT_EQ(cv::norm(ours, theirs, cv::NORM_INF), 0);
    }
  }
}

}  // namespace
}  // namespace vantage
