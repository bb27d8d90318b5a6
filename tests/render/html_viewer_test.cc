#include "tools/render/html_viewer.h"

#include <gtest/gtest.h>
#include <sys/wait.h>

#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <nlohmann/json.hpp>
#include <opencv2/imgcodecs.hpp>
#include <sstream>

#include "pipeline/model/error.h"
#include "tests/render/render_test_util.h"

namespace vantage {
namespace {

namespace fs = std::filesystem;

std::string ReadAll(const fs::path& path) {
  std::ifstream in(path, std::ios::binary);
  std::ostringstream s;
  s << in.rdbuf();
  return s.str();
}

// Chromium on PATH (Debian's `chromium`), or empty.
std::string FindChromium() {
  const char* path = std::getenv("PATH");
  std::istringstream dirs(path ? path : "");
  for (std::string dir; std::getline(dirs, dir, ':');) {
    for (const char* name : {"chromium", "chromium-browser"}) {
      const fs::path candidate = fs::path(dir) / name;
      if (access(candidate.c_str(), X_OK) == 0) return candidate.string();
    }
  }
  return "";
}

class HtmlViewerTest : public ::testing::Test {
 protected:
  void SetUp() override {
    dir_ = fs::path(::testing::TempDir()) /
           ("vantage_html_" + std::to_string(getpid()));
    fs::remove_all(dir_);
    fs::create_directories(dir_);
  }
  void TearDown() override { fs::remove_all(dir_); }
  fs::path dir_;
};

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
  const std::string chromium = FindChromium();
  if (chromium.empty()) {
    GTEST_SKIP() << "chromium is not installed (apt-get install chromium, or "
                    "tools/setup): the viewer was not opened in a browser";
  }
  ASSERT_TRUE(HtmlViewerAvailable())
      << "chromium is installed but this build has no HTML viewer (npm was "
         "missing at configure time)";
  const fs::path modules = fs::path(VANTAGE_VIEWER_BUILD) / "node_modules";
  ASSERT_TRUE(fs::exists(modules / "playwright-core")) << modules;

  const Reconstruction r = testing::PinholeScene(10, 20000);
  const fs::path page = dir_ / "view.html";
  const fs::path shot = dir_ / "shot.png";
  WriteHtmlViewer(CloudFromReconstruction(r), &r, page.string(), {});
  const std::string command = "NODE_PATH='" + modules.string() + "' '" +
                              VANTAGE_NODE + "' '" + VANTAGE_VIEWER_CHECK +
                              "' '" + chromium + "' '" + page.string() + "' '" +
                              shot.string() + "' 2>&1";
  FILE* pipe = popen(command.c_str(), "r");
  ASSERT_NE(pipe, nullptr);
  std::string output;
  char buffer[4096];
  while (fgets(buffer, sizeof buffer, pipe)) output += buffer;
  pclose(pipe);
  const size_t line = output.rfind("{\"ready\"");
  ASSERT_NE(line, std::string::npos) << output;
  const auto report = nlohmann::json::parse(output.substr(line));
  EXPECT_TRUE(report["ready"].get<bool>()) << output;
  EXPECT_TRUE(report["errors"].empty()) << report["errors"].dump(2);

  const cv::Mat picture = cv::imread(shot.string(), cv::IMREAD_COLOR);
  ASSERT_FALSE(picture.empty()) << output;
  EXPECT_EQ(picture.cols, 800);
  const cv::Vec3b clear(0x20, 0x1e, 0x1c);  // the page's clear colour, BGR
  const double share = testing::ShareNotBackground(picture, clear);
  std::cout << "viewer screenshot: " << 100 * share << " % not background\n";
  EXPECT_GT(share, 0.10);
}

}  // namespace
}  // namespace vantage
