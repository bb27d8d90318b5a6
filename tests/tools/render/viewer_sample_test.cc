// The HTML viewer on the embedded sample's model (fountain-P11 at 1024 px,
// reconstructed by the sample_radial_model fixture): it opens framed on the
// fountain's wall, not on the box that also holds the sparse far wall.
#include <gtest/gtest.h>

#include <filesystem>
#include <opencv2/imgcodecs.hpp>

#include "io/models/colmap_model.h"
#include "io/ply/ply_io.h"
#include "tests/support/temp_dir.h"
#include "tests/tools/render/viewer_framing.h"
#include "tools/render/html_viewer.h"

namespace vantage {
namespace {

namespace fs = std::filesystem;

TEST(ViewerOnTheSample, OpensFramedOnTheDensePartOfTheCloud) {
  const std::string chromium = testing::FindChromium();
  if (chromium.empty()) {
    GTEST_SKIP() << "chromium is not installed (apt-get install chromium, or "
                    "tools/setup): the viewer was not opened in a browser";
  }
  ASSERT_TRUE(HtmlViewerAvailable());
  const fs::path model_dir = fs::path(VANTAGE_SAMPLE_MODEL) / "sparse";
  if (!fs::exists(model_dir / "cameras.txt")) {
    GTEST_SKIP() << model_dir
                 << " is missing: run through ctest, whose fixture "
                    "sample_radial_model reconstructs the sample first";
  }
  const Reconstruction model = ReadColmapText(model_dir.string());
  const fs::path dir = testing::MakeTempDir("viewer_sample");  // kept
  const fs::path page = dir / "sample.html", shot = dir / "sample.png";
  const fs::path reset = dir / "reset.png";
  WriteHtmlViewer(CloudFromReconstruction(model), &model, page.string(), {});
  const nlohmann::json report =
      testing::ShootViewer(chromium, page, shot, reset);
  ASSERT_FALSE(report.is_null());
  EXPECT_TRUE(report["errors"].empty()) << report["errors"].dump(2);
  const cv::Mat picture = cv::imread(shot.string(), cv::IMREAD_COLOR);
  ASSERT_FALSE(picture.empty());
  // Measured: 47 % of the view, centroid at (0.49, 0.57). Framed on the
  // whole box, as before, the dense part covered 8 %, centroid at 0.38 of
  // the width (the fountain in the left third).
  testing::ExpectFramedOnTheDensePart("embedded sample", picture, 0.4);
  // "reset view", after the view was turned, comes back to the same
  // picture (to rendering noise: the point order is fixed).
  EXPECT_TRUE(report.value("turned_changed", false)) << report.dump();
  const cv::Mat after_reset = cv::imread(reset.string(), cv::IMREAD_COLOR);
  ASSERT_EQ(after_reset.size(), picture.size());
  const double mean_difference =
      cv::norm(picture, after_reset, cv::NORM_L1) / picture.total();
  std::cout << "after reset view: mean difference " << mean_difference
            << " grey levels (summed over channels)\n";
  EXPECT_LT(mean_difference, 1.0);
  fs::remove_all(dir);
}

}  // namespace
}  // namespace vantage
