#include "features/extraction/parallel_extraction.h"

#include <gtest/gtest.h>
#include <unistd.h>

#include <filesystem>
#include <fstream>
#include <iterator>
#include <opencv2/imgcodecs.hpp>
#include <opencv2/imgproc.hpp>
#include <stdexcept>
#include <string>
#include <vector>

#include "pipeline/base/error.h"
#include "tests/support/temp_dir_test.h"

namespace vantage {
namespace {

namespace fs = std::filesystem;

const std::string kFountain =
    std::string(VANTAGE_SHARED_DATASETS) + "/strecha/fountain-P11/images/";

struct Delivered {
  size_t index;
  ExtractionResult result;
};

std::vector<Delivered> RunAll(const std::vector<std::string>& paths,
                              const SiftOptions& options, int threads) {
  std::vector<Delivered> out;
  ExtractImagesInParallel(paths, options, threads,
                          [&out](size_t index, ExtractionResult result) {
                            out.push_back({index, std::move(result)});
                          });
  return out;
}

bool Same(const ExtractionResult& a, const ExtractionResult& b) {
  if (a.error != b.error || a.info.width != b.info.width ||
      a.info.height != b.info.height ||
      a.features.keypoints.size() != b.features.keypoints.size() ||
      !(a.features.descriptors == b.features.descriptors)) {
    return false;
  }
  for (size_t i = 0; i < a.features.keypoints.size(); ++i) {
    const Keypoint& p = a.features.keypoints[i];
    const Keypoint& q = b.features.keypoints[i];
    if (p.x != q.x || p.y != q.y || p.scale != q.scale || p.color != q.color) {
      return false;
    }
  }
  return true;
}

// Three real photos (fountain, reduced to 768x512 so the test is quick)
// interleaved with three bad files.
class ParallelExtractionTest : public TempDirTest {
 protected:
  void SetUp() override {
    if (!fs::exists(kFountain + "0000.jpg")) {
      GTEST_SKIP() << "real data absent: " << kFountain;
    }
    TempDirTest::SetUp();
    auto good = [&](const char* source, const char* name) {
      cv::Mat image = cv::imread(kFountain + source, cv::IMREAD_COLOR);
      cv::resize(image, image, cv::Size(768, 512), 0, 0, cv::INTER_AREA);
      const std::string path = (dir_ / name).string();
      EXPECT_TRUE(cv::imwrite(path, image));
      return path;
    };
    auto bad = [&](const char* name, const std::string& bytes) {
      const std::string path = (dir_ / name).string();
      std::ofstream(path, std::ios::binary) << bytes;
      return path;
    };
    const std::string first = good("0000.jpg", "a0000.jpg");
    std::ifstream in(first, std::ios::binary);
    const std::string jpeg(std::istreambuf_iterator<char>(in), {});
    paths_ = {first,
              bad("empty.jpg", ""),
              good("0001.jpg", "a0001.png"),
              bad("notes.png", "not a picture"),
              bad("half.jpg", jpeg.substr(0, jpeg.size() / 2)),
              good("0002.jpg", "a0002.tif")};
    good_ = {true, false, true, false, false, true};
  }
  std::vector<std::string> paths_;
  std::vector<bool> good_;
};

TEST_F(ParallelExtractionTest, ErrorsForBadImagesFeaturesForGoodInOrder) {
  const std::vector<Delivered> one = RunAll(paths_, SiftOptions(), 1);
  const std::vector<Delivered> two = RunAll(paths_, SiftOptions(), 2);
  ASSERT_EQ(one.size(), paths_.size());
  ASSERT_EQ(two.size(), paths_.size());
  for (size_t i = 0; i < paths_.size(); ++i) {
    SCOPED_TRACE(paths_[i]);
    EXPECT_EQ(one[i].index, i);  // delivered in input order
    EXPECT_EQ(two[i].index, i);
    const ExtractionResult& r = one[i].result;
    EXPECT_EQ(r.ok(), good_[i]) << r.error;
    if (good_[i]) {
      EXPECT_EQ(r.info.path, paths_[i]);
      EXPECT_EQ(r.info.width, 768);
      EXPECT_GT(r.features.keypoints.size(), 500u);
      EXPECT_EQ(r.features.descriptors.rows(),
                static_cast<int>(r.features.keypoints.size()));
    } else {
      EXPECT_EQ(r.error.find(paths_[i] + ": "), 0u) << r.error;
      EXPECT_TRUE(r.features.keypoints.empty());
    }
    EXPECT_TRUE(Same(one[i].result, two[i].result));
  }
  // The same as reading and extracting one image alone.
  const ImageFeatures alone =
      ExtractSift(ReadImage(paths_[2], nullptr), SiftOptions());
  EXPECT_TRUE(one[2].result.features.descriptors == alone.descriptors);
}

TEST_F(ParallelExtractionTest, ManyMoreImagesThanThreadsStayInOrder) {
  // 18 tasks on 2 threads: workers block on the bounded window while the
  // caller is slow to take results, and order must survive that.
  std::vector<std::string> paths;
  for (int round = 0; round < 3; ++round) {
    paths.insert(paths.end(), paths_.begin(), paths_.end());
  }
  SiftOptions small;
  small.max_image_size = 384;
  std::vector<Delivered> out;
  ExtractImagesInParallel(paths, small, 2,
                          [&out](size_t index, ExtractionResult result) {
                            if (index % 4 == 0) usleep(50 * 1000);
                            out.push_back({index, std::move(result)});
                          });
  ASSERT_EQ(out.size(), paths.size());
  for (size_t i = 0; i < paths.size(); ++i) {
    EXPECT_EQ(out[i].index, i);
    EXPECT_EQ(out[i].result.ok(), good_[i % paths_.size()]);
    EXPECT_TRUE(Same(out[i].result, out[i % paths_.size()].result));
  }
  // All cores (num_threads <= 0) gives the same.
  const std::vector<Delivered> all = RunAll(paths_, small, 0);
  ASSERT_EQ(all.size(), paths_.size());
  for (size_t i = 0; i < paths_.size(); ++i) {
    EXPECT_TRUE(Same(all[i].result, out[i].result));
  }
}

TEST_F(ParallelExtractionTest, CallbackExceptionStopsTheRun) {
  SiftOptions small;
  small.max_image_size = 256;
  size_t calls = 0;
  EXPECT_THROW(
      ExtractImagesInParallel(paths_, small, 2,
                              [&calls](size_t index, ExtractionResult) {
                                ++calls;
                                if (index == 1) {
                                  throw std::runtime_error("stop");
                                }
                              }),
      std::runtime_error);
  EXPECT_EQ(calls, 2u);
}

TEST(ParallelExtractionOptionsTest, InvalidOptionsThrowBeforeAnyWork) {
  SiftOptions bad;
  bad.sigma = -1;
  bool called = false;
  EXPECT_THROW(ExtractImagesInParallel(
                   {"/nonexistent/a.jpg"}, bad, 2,
                   [&called](size_t, ExtractionResult) { called = true; }),
               InputError);
  EXPECT_FALSE(called);
  ExtractImagesInParallel(
      {}, SiftOptions(), 2,
      [&called](size_t, ExtractionResult) { called = true; });
  EXPECT_FALSE(called);
}

}  // namespace
}  // namespace vantage
