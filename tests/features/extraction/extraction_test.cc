#include <gtest/gtest.h>

#include <cmath>
#include <filesystem>
#include <limits>
#include <opencv2/core.hpp>
#include <opencv2/imgproc.hpp>
#include <string>
#include <vector>

#include "features/extraction/sift_extractor.h"
#include "io/images/image_reader.h"
#include "pipeline/base/error.h"

namespace vantage {
namespace {

const std::string kFountain0 = std::string(VANTAGE_SHARED_DATASETS) +
                               "/strecha/fountain-P11/images/0000.jpg";

bool SameFeatures(const ImageFeatures& a, const ImageFeatures& b) {
  if (a.keypoints.size() != b.keypoints.size()) return false;
  for (size_t i = 0; i < a.keypoints.size(); ++i) {
    const Keypoint& p = a.keypoints[i];
    const Keypoint& q = b.keypoints[i];
    if (p.x != q.x || p.y != q.y || p.scale != q.scale ||
        p.orientation != q.orientation || p.color != q.color) {
      return false;
    }
  }
  return a.descriptors == b.descriptors;
}

// Orientations of one location are consecutive and share x, y and scale.
bool SameLocation(const Keypoint& p, const Keypoint& q) {
  return p.x == q.x && p.y == q.y && p.scale == q.scale;
}

size_t CountLocations(const ImageFeatures& features) {
  size_t count = 0;
  for (size_t i = 0; i < features.keypoints.size(); ++i) {
    if (i == 0 ||
        !SameLocation(features.keypoints[i], features.keypoints[i - 1])) {
      ++count;
    }
  }
  return count;
}

// A bright Gaussian blob of standard deviation `sigma` px whose centre is
// (cx, cy) in OpenCV's pixel indices, i.e. (cx + 0.5, cy + 0.5) in ours.
// Red and green rise with it, blue stays flat: its colour is known.
cv::Mat BlobImage(int size, double cx, double cy, double sigma) {
  cv::Mat image(size, size, CV_8UC3);
  for (int y = 0; y < size; ++y) {
    for (int x = 0; x < size; ++x) {
      const double d2 = (x - cx) * (x - cx) + (y - cy) * (y - cy);
      const double blob = std::exp(-d2 / (2 * sigma * sigma));
      image.at<cv::Vec3b>(y, x) =
          cv::Vec3b(40, cv::saturate_cast<uint8_t>(30 + 150 * blob),
                    cv::saturate_cast<uint8_t>(30 + 220 * blob));
    }
  }
  return image;
}

// The largest-scale keypoint: the blob itself, not its rim.
const Keypoint& Largest(const ImageFeatures& features) {
  size_t best = 0;
  for (size_t i = 1; i < features.keypoints.size(); ++i) {
    if (features.keypoints[i].scale > features.keypoints[best].scale) best = i;
  }
  return features.keypoints.at(best);
}

TEST(SiftOptionsTest, DefaultsAreValidAndBadValuesAreNamed) {
  EXPECT_EQ(SiftOptions().Check(), "");
  auto problem = [](void (*edit)(SiftOptions*)) {
    SiftOptions options;
    edit(&options);
    return options.Check();
  };
  EXPECT_NE(
      problem([](SiftOptions* o) { o->max_features = 0; }).find("max_features"),
      std::string::npos);
  EXPECT_NE(problem([](SiftOptions* o) {
              o->max_image_size = 8;
            }).find("max_image_size"),
            std::string::npos);
  EXPECT_NE(problem([](SiftOptions* o) {
              o->octave_layers = 0;
            }).find("octave_layers"),
            std::string::npos);
  EXPECT_NE(problem([](SiftOptions* o) {
              o->contrast_threshold = std::numeric_limits<double>::quiet_NaN();
            }).find("contrast_threshold"),
            std::string::npos);
  EXPECT_NE(problem([](SiftOptions* o) {
              o->edge_threshold = -1;
            }).find("edge_threshold"),
            std::string::npos);
  EXPECT_NE(problem([](SiftOptions* o) { o->sigma = 0; }).find("sigma"),
            std::string::npos);

  SiftOptions bad;
  bad.max_features = -5;
  EXPECT_THROW(ExtractSift(BlobImage(64, 32, 32, 4), bad), InputError);
}

// The pixel convention end to end: a blob centred on pixel index c must come
// out at c + 0.5, at full size and when detected on a half-size copy and
// mapped back (cv::SIFT alone reports it 0.25 px off, see the extractor).
TEST(SiftExtractorTest, LocatesSyntheticBlobWithPixelCentresAtHalf) {
  for (const double cx : {150.0, 150.3, 150.5}) {
    SCOPED_TRACE(cx);
    const double cy = 170.0;
    const cv::Mat image = BlobImage(320, cx, cy, 8);
    const ImageFeatures full = ExtractSift(image, SiftOptions());
    ASSERT_FALSE(full.keypoints.empty());
    const Keypoint& blob = Largest(full);
    EXPECT_NEAR(blob.x, cx + 0.5, 0.06);
    EXPECT_NEAR(blob.y, cy + 0.5, 0.06);
    // Colour: RGB of the pixel under the keypoint.
    const cv::Vec3b bgr =
        image.at<cv::Vec3b>(static_cast<int>(blob.y), static_cast<int>(blob.x));
    EXPECT_EQ(blob.color[0], bgr[2]);
    EXPECT_EQ(blob.color[1], bgr[1]);
    EXPECT_EQ(blob.color[2], bgr[0]);
    EXPECT_GT(blob.color[0], 200);  // red is high at the centre
    EXPECT_EQ(blob.color[2], 40);   // blue is flat

    SiftOptions half_size;
    half_size.max_image_size = 160;
    const ImageFeatures half = ExtractSift(image, half_size);
    ASSERT_FALSE(half.keypoints.empty());
    const Keypoint& mapped = Largest(half);
    EXPECT_NEAR(mapped.x, cx + 0.5, 0.12);
    EXPECT_NEAR(mapped.y, cy + 0.5, 0.12);
    EXPECT_NEAR(mapped.scale / blob.scale, 1.0, 0.1);
  }
}

TEST(SiftExtractorTest, FlatImageHasNoFeatures) {
  const cv::Mat flat(200, 300, CV_8UC1, cv::Scalar(128));
  const ImageFeatures features = ExtractSift(flat, SiftOptions());
  EXPECT_TRUE(features.keypoints.empty());
  EXPECT_EQ(features.descriptors.rows(), 0);
}

// Full-resolution fountain features with the default options, computed
// once for the tests that look at them.
class FountainTest : public ::testing::Test {
 protected:
  static void SetUpTestSuite() {
    if (!std::filesystem::exists(kFountain0)) return;
    image_ = new cv::Mat(ReadImage(kFountain0, nullptr));
    features_ = new ImageFeatures(ExtractSift(*image_, SiftOptions()));
  }
  static void TearDownTestSuite() {
    delete image_;
    delete features_;
    image_ = nullptr;
    features_ = nullptr;
  }
  void SetUp() override {
    if (features_ == nullptr) {
      GTEST_SKIP() << "real data absent: " << kFountain0;
    }
  }
  static cv::Mat* image_;
  static ImageFeatures* features_;
};

cv::Mat* FountainTest::image_ = nullptr;
ImageFeatures* FountainTest::features_ = nullptr;

TEST_F(FountainTest, FindsThousandsOfKeypointsInsideTheImage) {
  const ImageFeatures& f = *features_;
  ASSERT_EQ(image_->cols, 3072);
  ASSERT_EQ(image_->rows, 2048);
  // COLMAP's default finds more than its 8192 cap here; so do we. The cap
  // counts locations, and some have a second orientation.
  EXPECT_EQ(CountLocations(f), 8192u);
  EXPECT_GT(f.keypoints.size(), 8192u * 11 / 10);
  EXPECT_LE(f.keypoints.size(), 2 * 8192u);
  ASSERT_EQ(f.descriptors.rows(), static_cast<int>(f.keypoints.size()));
  int coloured = 0;
  for (const Keypoint& kp : f.keypoints) {
    ASSERT_GE(kp.x, 0);
    ASSERT_LE(kp.x, 3072);
    ASSERT_GE(kp.y, 0);
    ASSERT_LE(kp.y, 2048);
    ASSERT_GT(kp.scale, 1);  // no detection finer than a pixel and a half
    ASSERT_GE(kp.orientation, 0);
    ASSERT_LT(kp.orientation, 2 * M_PI + 1e-6);
    if (kp.color[0] != kp.color[1] || kp.color[1] != kp.color[2]) ++coloured;
  }
  EXPECT_GT(coloured, 4000);  // a colour photo, sampled in colour
}

TEST_F(FountainTest, DescriptorsAreUnsaturatedRootSift) {
  const Descriptors& d = features_->descriptors;
  int max_value = 0;
  for (int r = 0; r < d.rows(); ++r) {
    double sum_sq = 0;
    for (int c = 0; c < 128; ++c) {
      const double v = d(r, c) / 512.0;
      sum_sq += v * v;
      max_value = std::max<int>(max_value, d(r, c));
    }
    // RootSIFT has unit L2 norm; rounding to bytes moves it a little.
    ASSERT_NEAR(sum_sq, 1.0, 0.03) << "row " << r;
  }
  EXPECT_LT(max_value, 255);  // nothing clipped by the byte conversion
  EXPECT_GT(max_value, 100);  // and the 512 scale uses the range
}

TEST_F(FountainTest, HalfSizeDetectionMapsBackOntoFullSize) {
  SiftOptions half_size;
  half_size.max_image_size = 1536;
  const ImageFeatures half = ExtractSift(*image_, half_size);
  ASSERT_GT(half.keypoints.size(), 3000u);
  // Coarse grid of the full-size keypoints for nearest-neighbour look-ups.
  const float cell = 4;
  std::vector<std::vector<int>> grid((3072 / 4 + 1) * (2048 / 4 + 1));
  auto cell_of = [&](float x, float y) {
    return static_cast<int>(y / cell) * (3072 / 4 + 1) +
           static_cast<int>(x / cell);
  };
  for (size_t i = 0; i < features_->keypoints.size(); ++i) {
    const Keypoint& kp = features_->keypoints[i];
    grid[cell_of(kp.x, kp.y)].push_back(static_cast<int>(i));
  }
  int matched = 0;
  double sum_dx = 0, sum_dy = 0;
  const size_t tested = 2000;  // the strongest half-size keypoints
  for (size_t i = 0; i < tested; ++i) {
    const Keypoint& h = half.keypoints[i];
    double best = 2.0 * 2.0;  // within 2 full-size px
    const Keypoint* nearest = nullptr;
    for (int gy = -1; gy <= 1; ++gy) {
      for (int gx = -1; gx <= 1; ++gx) {
        const float x = h.x + gx * cell, y = h.y + gy * cell;
        if (x < 0 || y < 0 || x >= 3072 || y >= 2048) continue;
        for (int j : grid[cell_of(x, y)]) {
          const Keypoint& f = features_->keypoints[j];
          const double d2 =
              (f.x - h.x) * (f.x - h.x) + (f.y - h.y) * (f.y - h.y);
          if (d2 < best && std::abs(f.scale / h.scale - 1) < 0.3) {
            best = d2;
            nearest = &f;
          }
        }
      }
    }
    if (nearest != nullptr) {
      ++matched;
      sum_dx += h.x - nearest->x;
      sum_dy += h.y - nearest->y;
    }
  }
  EXPECT_GT(matched, static_cast<int>(tested * 0.6));
  // No systematic shift between the two: the mapping is right to a
  // fraction of a pixel (a lost half-pixel offset would show here).
  EXPECT_LT(std::abs(sum_dx / matched), 0.15);
  EXPECT_LT(std::abs(sum_dy / matched), 0.15);
}

TEST(SiftExtractorRealTest, DeterministicForAnyThreadCountAndCapIsAPrefix) {
  if (!std::filesystem::exists(kFountain0)) {
    GTEST_SKIP() << "real data absent: " << kFountain0;
  }
  const cv::Mat image = ReadImage(kFountain0, nullptr);
  SiftOptions options;
  options.max_image_size = 1024;
  const int threads = cv::getNumThreads();
  cv::setNumThreads(1);
  const ImageFeatures one = ExtractSift(image, options);
  cv::setNumThreads(2);
  const ImageFeatures two = ExtractSift(image, options);
  const ImageFeatures again = ExtractSift(image, options);
  cv::setNumThreads(threads);
  ASSERT_GT(one.keypoints.size(), 1000u);
  EXPECT_TRUE(SameFeatures(one, two));
  EXPECT_TRUE(SameFeatures(two, again));

  // Keypoints come strongest first, so a smaller cap keeps a prefix. The
  // cap counts locations; a location keeps up to two orientations.
  SiftOptions capped = options;
  capped.max_features = 300;
  const ImageFeatures few = ExtractSift(image, capped);
  EXPECT_EQ(CountLocations(few), 300u);
  ASSERT_GT(few.keypoints.size(), 300u);  // some locations have two peaks
  ASSERT_LE(few.keypoints.size(), 600u);
  const size_t kept = few.keypoints.size();
  ImageFeatures prefix;
  prefix.keypoints.assign(one.keypoints.begin(), one.keypoints.begin() + kept);
  prefix.descriptors = one.descriptors.topRows(kept);
  EXPECT_TRUE(SameFeatures(few, prefix));

  // One orientation per location: exactly the cap, and the first
  // orientation of each location of the two-orientation run.
  SiftOptions upright_count = capped;
  upright_count.max_orientations = 1;
  const ImageFeatures single = ExtractSift(image, upright_count);
  ASSERT_EQ(single.keypoints.size(), 300u);
  EXPECT_EQ(CountLocations(single), 300u);
  size_t location = 0;
  for (size_t i = 0; i < few.keypoints.size(); ++i) {
    if (i > 0 && SameLocation(few.keypoints[i], few.keypoints[i - 1])) {
      continue;
    }
    ASSERT_EQ(single.keypoints[location].orientation,
              few.keypoints[i].orientation);
    ASSERT_TRUE(single.descriptors.row(location) == few.descriptors.row(i));
    ++location;
  }

  // Without RootSIFT: OpenCV's L2-normalised bytes, also unit length.
  SiftOptions plain = capped;
  plain.root_sift = false;
  const ImageFeatures l2 = ExtractSift(image, plain);
  ASSERT_EQ(l2.keypoints.size(), few.keypoints.size());
  EXPECT_FALSE(l2.descriptors == few.descriptors);
  for (int r = 0; r < l2.descriptors.rows(); ++r) {
    const double norm = l2.descriptors.row(r).cast<double>().norm() / 512;
    ASSERT_NEAR(norm, 1.0, 0.03) << "row " << r;
  }
}

}  // namespace
}  // namespace vantage
