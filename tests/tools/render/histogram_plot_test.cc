#include "tools/render/histogram_plot.h"

#include <gtest/gtest.h>

#include <filesystem>
#include <opencv2/imgcodecs.hpp>
#include <stdexcept>

#include "pipeline/base/error.h"
#include "tests/support/temp_dir.h"

namespace vantage {
namespace {

bool IsBar(const cv::Vec3b& bgr) {  // the bars' blue, not grey or black
  return bgr[0] > 150 && bgr[2] < 80 && bgr[0] - bgr[2] > 100;
}

// Height in pixels of the bar under column x.
int BarHeight(const cv::Mat& picture, int x) {
  int count = 0;
  for (int y = 0; y < picture.rows; ++y)
    count += IsBar(picture.at<cv::Vec3b>(y, x));
  return count;
}

TEST(HistogramPlotTest, BarsAreAsTallAsTheirCounts) {
  const testing::ScopedTempDir temp("histogram");
  const std::string path = temp.Sub("histogram.png");
  Histogram h;
  h.title = "Track length";
  h.x_label = "images per point";
  h.edges = {2, 3, 4, 5, 6};
  h.counts = {0, 50, 100, 25};
  WriteHistogramPng(h, path, 900, 540);
  const cv::Mat picture = cv::imread(path, cv::IMREAD_COLOR);
  ASSERT_EQ(picture.cols, 900);
  ASSERT_EQ(picture.rows, 540);
  // Find the bars left to right: runs of columns with bar pixels.
  std::vector<int> heights;
  int previous = 0;
  for (int x = 0; x < picture.cols; ++x) {
    const int height = BarHeight(picture, x);
    if (height > 0 && previous == 0) heights.push_back(height);
    previous = height;
  }
  ASSERT_EQ(heights.size(), 3u);  // the empty first bin has no bar
  EXPECT_NEAR(static_cast<double>(heights[1]) / heights[0], 2.0, 0.05);
  EXPECT_NEAR(static_cast<double>(heights[2]) / heights[0], 0.5, 0.05);
  EXPECT_GT(heights[1], picture.rows / 3);  // the tallest bar fills the plot
  // The empty bin sits left of the first bar: a quarter of the plot width.
  int first_bar_x = 0;
  while (BarHeight(picture, first_bar_x) == 0) ++first_bar_x;
  EXPECT_GT(first_bar_x, picture.cols / 4);
  std::filesystem::remove(path);
}

TEST(HistogramPlotTest, InconsistentHistogramsAndBadPathsAreRefused) {
  Histogram h;
  h.edges = {0, 1, 2};
  h.counts = {1};
  EXPECT_THROW(WriteHistogramPng(h, "/tmp/unused.png"), std::invalid_argument);
  h.counts = {1, -1};
  EXPECT_THROW(WriteHistogramPng(h, "/tmp/unused.png"), std::invalid_argument);
  h.counts = {1, 2};
  h.edges = {0, 2, 1};
  EXPECT_THROW(WriteHistogramPng(h, "/tmp/unused.png"), std::invalid_argument);
  h.edges = {0, 1, 2};
  // An output folder that does not exist is an I/O failure (exit 4).
  EXPECT_THROW(WriteHistogramPng(h, "/nonexistent-dir/plot.png"), IoError);
}

}  // namespace
}  // namespace vantage
