// `--masks DIR` through the built binary: a mask of the wrong size or one
// that is no image is one line naming it, exit code 2 and nothing written
// (no workspace, no output); a changed mask re-extracts a resumed
// workspace; shards extracted with and without masks are not merged.
#include <gtest/gtest.h>

#include <filesystem>
#include <fstream>
#include <nlohmann/json.hpp>
#include <opencv2/imgcodecs.hpp>
#include <opencv2/imgproc.hpp>

#include "tests/support/synthetic_video.h"
#include "tests/support/temp_dir.h"
#include "tests/support/vantage_cli.h"

namespace vantage {
namespace {

namespace fs = std::filesystem;
using testing::CommandRun;
using testing::RunVantage;
using testing::ScopedTempDir;

void ExpectOneLineNaming(const CommandRun& run, const std::string& file) {
  EXPECT_EQ(run.exit_code, 2) << run.output;
  EXPECT_NE(run.output.find(file + ": "), std::string::npos) << run.output;
  ASSERT_FALSE(run.output.empty());
  EXPECT_EQ(run.output.find('\n'), run.output.size() - 1) << run.output;
}

// Two 320 x 240 views of the synthetic room (textured: SIFT finds plenty),
// a.png and b.png, and DIR/masks/ with a mask for each ignoring its left
// quarter.
void WriteImagesAndMasks(const ScopedTempDir& dir) {
  fs::create_directories(dir.Sub("images"));
  fs::create_directories(dir.Sub("masks"));
  const testing::SyntheticRoom room;
  cv::Mat mask(240, 320, CV_8U, cv::Scalar(255));
  mask.colRange(0, 80).setTo(0);
  for (const auto& [name, s] :
       {std::pair<std::string, double>{"a.png", -0.3}, {"b.png", 0.3}}) {
    cv::imwrite(dir.Sub("images/" + name), room.Render(s, 320, 240));
    cv::imwrite(dir.Sub("masks/" + name + ".png"), mask);
  }
}

nlohmann::json FeaturesReport(const std::string& workspace) {
  std::ifstream in(workspace + "/report.json");
  return nlohmann::json::parse(in)["features"];
}

TEST(MasksCli, AMaskOfTheWrongSizeIsOneLineNamingItAndLeavesNothing) {
  ScopedTempDir dir("masks_cli");
  WriteImagesAndMasks(dir);
  const std::string bad = dir.Sub("masks/b.png.png");
  cv::imwrite(bad, cv::Mat(200, 300, CV_8U, cv::Scalar(255)));
  const std::string ws = dir.Sub("ws");
  CommandRun run = RunVantage("features " + dir.Sub("images") + " -w " + ws +
                              " --masks " + dir.Sub("masks"));
  std::cout << run.output;
  ExpectOneLineNaming(run, bad);
  EXPECT_NE(run.output.find("300x200 px"), std::string::npos) << run.output;
  EXPECT_NE(run.output.find("b.png is 320x240 px"), std::string::npos)
      << run.output;
  EXPECT_FALSE(fs::exists(ws));

  const std::string out = dir.Sub("out");
  run = RunVantage("reconstruct " + dir.Sub("images") + " -o " + out +
                   " --masks " + dir.Sub("masks"));
  std::cout << run.output;
  ExpectOneLineNaming(run, bad);
  EXPECT_FALSE(fs::exists(out));
  EXPECT_FALSE(fs::exists(out + ".workspace"));
}

TEST(MasksCli, AMaskThatIsNoImageIsOneLineNamingIt) {
  ScopedTempDir dir("masks_cli");
  WriteImagesAndMasks(dir);
  const std::string bad = dir.Sub("masks/a.png.png");
  std::ofstream(bad) << "not a png";
  const std::string ws = dir.Sub("ws");
  const CommandRun run = RunVantage("features " + dir.Sub("images") + " -w " +
                                    ws + " --masks " + dir.Sub("masks"));
  std::cout << run.output;
  ExpectOneLineNaming(run, bad);
  EXPECT_NE(run.output.find("not a readable mask"), std::string::npos)
      << run.output;
  EXPECT_FALSE(fs::exists(ws));
}

TEST(MasksCli, MasksAreReportedAndAChangedMaskReextracts) {
  ScopedTempDir dir("masks_cli");
  WriteImagesAndMasks(dir);
  fs::remove(dir.Sub("masks/b.png.png"));  // b is used whole
  const std::string ws = dir.Sub("ws");
  const std::string args = "features " + dir.Sub("images") + " -w " + ws +
                           " --masks " + dir.Sub("masks") + " --threads 1";
  CommandRun run = RunVantage(args);
  ASSERT_EQ(run.exit_code, 0) << run.output;
  EXPECT_NE(run.output.find("1 of 2 images have one"), std::string::npos)
      << run.output;
  nlohmann::json report = FeaturesReport(ws);
  EXPECT_EQ(report["masks"]["images_with_mask"], 1);
  EXPECT_EQ(report["masks"]["images_without_mask"], 1);
  EXPECT_DOUBLE_EQ(report["masks"]["masked_share"]["a.png"].get<double>(),
                   0.25);
  EXPECT_TRUE(report["options"].contains("masks"));

  run = RunVantage(args);  // the same masks: nothing to do
  ASSERT_EQ(run.exit_code, 0) << run.output;
  EXPECT_EQ(FeaturesReport(ws)["images_extracted"], 0);

  cv::Mat half(240, 320, CV_8U, cv::Scalar(255));
  half.colRange(0, 160).setTo(0);
  cv::imwrite(dir.Sub("masks/a.png.png"), half);
  run = RunVantage(args);
  ASSERT_EQ(run.exit_code, 0) << run.output;
  EXPECT_NE(run.output.find("the masks changed"), std::string::npos)
      << run.output;
  report = FeaturesReport(ws);
  EXPECT_EQ(report["images_extracted"], 2);
  EXPECT_TRUE(report["masks"]["reextracted_because_changed"].get<bool>());
  EXPECT_DOUBLE_EQ(report["masks"]["masked_share"]["a.png"].get<double>(), 0.5);

  // Without --masks the options differ in the masks alone: extracted
  // again, unmasked.
  run = RunVantage("features " + dir.Sub("images") + " -w " + ws);
  ASSERT_EQ(run.exit_code, 0) << run.output;
  EXPECT_EQ(FeaturesReport(ws)["images_extracted"], 2);
  EXPECT_FALSE(FeaturesReport(ws)["options"].contains("masks"));
}

// A mask folder inside the image folder: its PNGs are masks, not photos.
TEST(MasksCli, AMaskFolderInsideTheImageFolderIsNotReadAsPhotos) {
  ScopedTempDir dir("masks_cli");
  WriteImagesAndMasks(dir);
  fs::rename(dir.Sub("masks"), dir.Sub("images/masks"));
  const std::string ws = dir.Sub("ws");
  const CommandRun run = RunVantage("features " + dir.Sub("images") + " -w " +
                                    ws + " --masks " + dir.Sub("images/masks"));
  ASSERT_EQ(run.exit_code, 0) << run.output;
  const nlohmann::json report = FeaturesReport(ws);
  EXPECT_EQ(report["images_found"], 2) << run.output;
  EXPECT_EQ(report["masks"]["images_with_mask"], 2) << run.output;
}

TEST(MasksCli, ShardsWithAndWithoutMasksAreNotMerged) {
  ScopedTempDir dir("masks_cli");
  WriteImagesAndMasks(dir);
  const std::string ws = dir.Sub("ws");
  const std::string images = dir.Sub("images");
  CommandRun run = RunVantage("features " + images + " -w " + ws +
                              " --shard 0/2 --masks " + dir.Sub("masks"));
  ASSERT_EQ(run.exit_code, 0) << run.output;
  run = RunVantage("features " + images + " -w " + ws + " --shard 1/2");
  ASSERT_EQ(run.exit_code, 0) << run.output;
  run = RunVantage("merge -w " + ws);
  std::cout << run.output;
  EXPECT_EQ(run.exit_code, 2) << run.output;
  EXPECT_NE(run.output.find("other options than shard 0 (masks)"),
            std::string::npos)
      << run.output;

  // With the masks, shard 1 is extracted again (its masks changed) and
  // both shards, hashing the whole folder's masks, agree.
  run = RunVantage("features " + images + " -w " + ws +
                   " --shard 1/2 --masks " + dir.Sub("masks"));
  ASSERT_EQ(run.exit_code, 0) << run.output;
  run = RunVantage("merge -w " + ws);
  ASSERT_EQ(run.exit_code, 0) << run.output;
  run = RunVantage("features " + images + " -w " + ws + " --masks " +
                   dir.Sub("masks"));
  ASSERT_EQ(run.exit_code, 0) << run.output;
  EXPECT_EQ(FeaturesReport(ws)["images_skipped"], 2) << run.output;
}

}  // namespace
}  // namespace vantage
