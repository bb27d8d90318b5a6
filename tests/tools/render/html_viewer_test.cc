#include "tools/render/html_viewer.h"

#include <gtest/gtest.h>
#include <sys/wait.h>

#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <nlohmann/json.hpp>
#include <opencv2/imgcodecs.hpp>
#include <random>
#include <sstream>

#include "pipeline/base/error.h"
#include "tests/support/temp_dir_test.h"
#include "tests/tools/render/render_test_util.h"
#include "tests/tools/render/viewer_framing.h"

namespace vantage {
namespace {

namespace fs = std::filesystem;

std::string ReadAll(const fs::path& path) {
  std::ifstream in(path, std::ios::binary);
  std::ostringstream s;
  s << in.rdbuf();
  return s.str();
}

using HtmlViewerTest = TempDirTest;

TEST_F(HtmlViewerTest, OnePageWithTheDataAndNoExternalReferences) {
  if (!HtmlViewerAvailable()) {
    GTEST_SKIP() << "built without the HTML viewer (npm missing at configure)";
  }
  const Reconstruction r = testing::PinholeScene(8, 3000);
  const PointCloud cloud = CloudFromReconstruction(r);
  HtmlViewerOptions options;
  options.title = "fountain <test> & co";
  options.max_points = 1000;
  const fs::path page = dir_ / "view.html";
  const HtmlViewerResult result =
      WriteHtmlViewer(cloud, &r, page.string(), options);
  EXPECT_EQ(result.points_total, cloud.xyz.size());
  EXPECT_EQ(result.points_shown, 1000u);
  const std::string html = ReadAll(page);
  EXPECT_NE(html.find("<title>fountain &lt;test&gt; &amp; co</title>"),
            std::string::npos);
  EXPECT_EQ(html.find("<script src"), std::string::npos);
  EXPECT_EQ(html.find("<link rel=\"stylesheet\""), std::string::npos);
  EXPECT_NE(html.find("OrbitControls"), std::string::npos);  // three inlined
  // The metadata block says what was subsampled.
  const std::string open =
      "<script id=\"vantage-meta\" type=\"application/json\">";
  const size_t at = html.find(open);
  ASSERT_NE(at, std::string::npos);
  const size_t end = html.find("</script>", at);
  const auto meta = nlohmann::json::parse(
      html.substr(at + open.size(), end - at - open.size()));
  EXPECT_EQ(meta["points_total"], cloud.xyz.size());
  EXPECT_EQ(meta["points_shown"], 1000);
  EXPECT_EQ(meta["cameras"], 8);
  EXPECT_EQ(meta["segments"], 8 * 8);
  EXPECT_FALSE(fs::exists(page.string() + ".tmp"));

  EXPECT_THROW(
      WriteHtmlViewer(cloud, &r, (dir_ / "no/such/dir.html").string(), options),
      IoError);
}

TEST_F(HtmlViewerTest, RendersInHeadlessChromiumWithoutErrors) {
  const std::string chromium = testing::FindChromium();
  if (chromium.empty()) {
    GTEST_SKIP() << "chromium is not installed (apt-get install chromium, or "
                    "tools/setup): the viewer was not opened in a browser";
  }
  ASSERT_TRUE(HtmlViewerAvailable())
      << "chromium is installed but this build has no HTML viewer (npm was "
         "missing at configure time)";
  const Reconstruction r = testing::PinholeScene(10, 20000);
  const fs::path page = dir_ / "view.html";
  const fs::path shot = dir_ / "shot.png";
  WriteHtmlViewer(CloudFromReconstruction(r), &r, page.string(), {});
  const nlohmann::json report = testing::ShootViewer(chromium, page, shot);
  ASSERT_FALSE(report.is_null());
  EXPECT_TRUE(report["ready"].get<bool>()) << report.dump();
  EXPECT_TRUE(report["errors"].empty()) << report["errors"].dump(2);

  const cv::Mat picture = cv::imread(shot.string(), cv::IMREAD_COLOR);
  ASSERT_FALSE(picture.empty()) << report.dump();
  EXPECT_EQ(picture.cols, 800);
  const cv::Vec3b clear(0x20, 0x1e, 0x1c);  // the page's clear colour, BGR
  const double share = testing::ShareNotBackground(picture, clear);
  std::cout << "viewer screenshot: " << 100 * share << " % not background\n";
  EXPECT_GT(share, 0.10);
  testing::ExpectFramedOnTheDensePart("synthetic scene", picture, 0.3);
}

// A cloud with 1% of its points far away on one side (a distant building,
// sky): the view still opens on the other 99%.
TEST_F(HtmlViewerTest, OpensFramedOnTheDensePartDespiteFarOutliers) {
  const std::string chromium = testing::FindChromium();
  if (chromium.empty()) {
    GTEST_SKIP() << "chromium is not installed (apt-get install chromium, or "
                    "tools/setup): the viewer was not opened in a browser";
  }
  ASSERT_TRUE(HtmlViewerAvailable());
  const Reconstruction r = testing::PinholeScene(10, 20000);
  PointCloud cloud = CloudFromReconstruction(r);
  Eigen::Vector3f low = cloud.xyz[0], high = cloud.xyz[0];
  for (const Eigen::Vector3f& p : cloud.xyz) {
    low = low.cwiseMin(p);
    high = high.cwiseMax(p);
  }
  const Eigen::Vector3f size = high - low;
  std::mt19937 rng(5);
  std::uniform_real_distribution<float> unit(0, 1);
  const size_t outliers = cloud.xyz.size() / 99;  // 1% of the total
  for (size_t i = 0; i < outliers; ++i) {
    // 10 to 30 scene sizes off to one side and up, spread over a patch
    // as large as the scene.
    const float far = 10 + 20 * unit(rng);
    cloud.xyz.push_back(
        low +
        Eigen::Vector3f(far * size.x(), unit(rng) * size.y(), far * size.z()) +
        Eigen::Vector3f(unit(rng), unit(rng), unit(rng)).cwiseProduct(size));
    cloud.rgb.push_back({220, 220, 220});
  }
  const fs::path page = dir_ / "outliers.html";
  const fs::path shot = dir_ / "outliers.png";
  WriteHtmlViewer(cloud, &r, page.string(), {});
  const nlohmann::json report = testing::ShootViewer(chromium, page, shot);
  ASSERT_FALSE(report.is_null());
  EXPECT_TRUE(report["errors"].empty()) << report["errors"].dump(2);
  const cv::Mat picture = cv::imread(shot.string(), cv::IMREAD_COLOR);
  ASSERT_FALSE(picture.empty());
  testing::ExpectFramedOnTheDensePart("1% far outliers", picture, 0.3);
}

}  // namespace
}  // namespace vantage
