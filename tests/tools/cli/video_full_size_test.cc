// `vantage reconstruct` on the shared phone video (../shared/datasets/video/
// beer-can.mp4: 706 frames, 720x1280, walking round a can): the frames
// chosen by parallax and sharpness make one model holding all of them.
// The time against every third frame (the usual way to feed a video to a
// photo pipeline) reconstructed as a folder is measured by
// `tools/bench-large --parts video`, not here. A minute on 2 cores;
// skipped when ../shared/datasets is absent.
#include <gtest/gtest.h>

#include <filesystem>
#include <fstream>
#include <iostream>
#include <nlohmann/json.hpp>
#include <string>

#include "tests/support/vantage_cli.h"

namespace vantage {
namespace {

namespace fs = std::filesystem;

nlohmann::json ReadReport(const fs::path& out) {
  std::ifstream in(out / "report.json");
  return nlohmann::json::parse(in);
}

void Print(const std::string& what, const nlohmann::json& r) {
  const nlohmann::json& s = r["stages"];
  std::cout << what << ": " << r["images_registered"] << " / "
            << r["images_total"] << " registered, " << r["models"].size()
            << " model(s), " << r["points"] << " points, mean error "
            << r["mean_reprojection_error_px"] << " px; seconds: video "
            << (s.contains("video") ? s["video"]["seconds"].get<double>() : 0)
            << ", features " << s["features"]["seconds"] << ", matching "
            << s["matching"]["seconds"] << ", mapping "
            << s["mapping"]["seconds"] << ", total " << r["total_seconds"]
            << "\n";
}

TEST(FullSize, BeerCanVideoGivesOneModelOfItsChosenFrames) {
  const std::string video =
      std::string(VANTAGE_SHARED_DATASETS) + "/video/beer-can.mp4";
  if (!fs::exists(video)) {
    GTEST_SKIP() << video << " not found (the shared datasets are absent)";
  }
  const fs::path dir = testing::MakeTempDir("beer_can");
  const testing::CommandRun run =
      testing::RunVantage("reconstruct " + video + " -o " +
                          (dir / "video").string() + " --threads 2 --quiet");
  ASSERT_EQ(run.exit_code, 0) << run.output;
  const nlohmann::json ours = ReadReport(dir / "video");
  const nlohmann::json& v = ours["video"];
  EXPECT_EQ(v["frames_decoded"], 706);
  const int kept = v["frames_kept"];
  std::cout << "beer-can.mp4: " << kept << " of 706 frames kept ("
            << v["collapses"] << " tracking collapses)\n";
  Print("chosen frames", ours);
  // Measured: 100 frames at 4% of the diagonal, all in one model.
  EXPECT_GE(kept, 50);
  EXPECT_LE(kept, 200);
  EXPECT_EQ(ours["models"].size(), 1u);
  EXPECT_GE(ours["images_registered"].get<int>(), kept * 95 / 100);
  EXPECT_LT(ours["mean_reprojection_error_px"].get<double>(), 1.0);
  fs::remove_all(dir);
}

}  // namespace
}  // namespace vantage
