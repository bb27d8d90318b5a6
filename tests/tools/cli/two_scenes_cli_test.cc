// `vantage reconstruct` on one folder holding photos of two unrelated
// scenes: it must build one model per scene, never one model mixing them.
#include <gtest/gtest.h>

#include <filesystem>
#include <fstream>
#include <nlohmann/json.hpp>
#include <opencv2/imgcodecs.hpp>
#include <opencv2/imgproc.hpp>
#include <set>
#include <string>

#include "tests/support/vantage_cli.h"

namespace vantage {
namespace {

namespace fs = std::filesystem;

const std::string kSample =
    std::string(VANTAGE_SOURCE_DIR) + "/datasets/sample/fountain-P11";
const std::string kHerzJesu =
    std::string(VANTAGE_SHARED_DATASETS) + "/strecha/Herz-Jesus-P8";

TEST(ReconstructCli, AFolderOfTwoUnrelatedScenesGivesTwoModels) {
  if (!fs::exists(kHerzJesu + "/images/0000.jpg")) {
    GTEST_SKIP() << "Herz-Jesus-P8 not found under " VANTAGE_SHARED_DATASETS
                    " (the shared datasets are absent)";
  }
  const fs::path dir = testing::MakeTempDir("two_scenes");
  const fs::path images = dir / "images";
  fs::create_directories(images);
  // Five fountain photos of the embedded sample (1024x683) and four of
  // Herz-Jesus brought to the same size: the Strecha sets share one
  // camera, so the sample's intrinsics hold for both.
  for (const char* name : {"0003", "0004", "0005", "0006", "0007"}) {
    fs::copy_file(kSample + "/images/" + name + ".jpg",
                  images / (std::string("fountain_") + name + ".jpg"));
  }
  const cv::Mat sample = cv::imread(kSample + "/images/0000.jpg");
  ASSERT_FALSE(sample.empty());
  for (const char* name : {"0000", "0001", "0002", "0003"}) {
    cv::Mat full = cv::imread(kHerzJesu + "/images/" + name + ".jpg");
    ASSERT_FALSE(full.empty()) << name;
    cv::Mat small;
    cv::resize(full, small, sample.size(), 0, 0, cv::INTER_AREA);
    cv::imwrite((images / (std::string("herzjesu_") + name + ".jpg")).string(),
                small, {cv::IMWRITE_JPEG_QUALITY, 95});
  }
  const fs::path out = dir / "out";
  const testing::CommandRun run = testing::RunVantage(
      "reconstruct " + images.string() + " -o " + out.string() +
      " --intrinsics " + testing::IntrinsicsFromK(kSample + "/K.txt") +
      " --threads 2 --quiet");
  ASSERT_EQ(run.exit_code, 0) << run.output;

  std::ifstream in(out / "report.json");
  const nlohmann::json report = nlohmann::json::parse(in);
  ASSERT_EQ(report["models"].size(), 2u) << report["models"].dump(1);
  EXPECT_TRUE(report["images_not_registered"].empty())
      << report["images_not_registered"].dump(1);
  // Largest first; each model holds the photos of one scene, all of them.
  const char* scene[] = {"fountain_", "herzjesu_"};
  const size_t count[] = {5, 4};
  for (size_t m = 0; m < 2; ++m) {
    const nlohmann::json& model = report["models"][m];
    EXPECT_EQ(model["registered_images"], count[m]) << "model " << m;
    for (const nlohmann::json& image : model["images"]) {
      EXPECT_EQ(image["name"].get<std::string>().rfind(scene[m], 0), 0u)
          << "model " << m << " holds " << image["name"];
    }
    EXPECT_LT(model["mean_reprojection_error_px"].get<double>(), 1.0);
    EXPECT_TRUE(fs::exists(out / "models" / std::to_string(m) / "points.ply"));
    EXPECT_TRUE(
        fs::exists(out / "models" / std::to_string(m) / "sparse/images.txt"));
  }
  fs::remove_all(dir);
}

}  // namespace
}  // namespace vantage
