// Internet photos of one landmark (ten cameras, sizes, crops and lights):
// why a collection falls apart into several models, each cause tested.
//  - retrieval recall on unlike photos: with few neighbours per image the
//    photos rank each other low; the connectivity repair (more pairs for
//    the images the view graph or the mapper left out) must bring every
//    photo back into one model;
//  - camera grouping: ten cameras, ten intrinsics (never one shared);
//  - a collapsed model (images seeing almost no points) is discarded, not
//    reported as a model.
#include <gtest/gtest.h>

#include <filesystem>
#include <fstream>
#include <iterator>
#include <nlohmann/json.hpp>
#include <string>

#include "tests/support/vantage_cli.h"

namespace vantage {
namespace {

namespace fs = std::filesystem;

const std::string kSacreCoeur =
    std::string(VANTAGE_SHARED_DATASETS) + "/internet/sacre_coeur";

nlohmann::json Reconstruct(const fs::path& dir, const std::string& extra) {
  const fs::path out = dir / "out";
  const testing::CommandRun run =
      testing::RunVantage("reconstruct " + kSacreCoeur + " -o " + out.string() +
                          " --threads 2 --quiet " + extra);
  EXPECT_EQ(run.exit_code, 0) << run.output;
  std::ifstream in(out / "report.json");
  return nlohmann::json::parse(in);
}

// COLMAP 3.8 (exhaustive, one camera per image) registers all ten in one
// model at 0.34 px (the dataset's README).
TEST(InternetPhotos, RetrievalWithFewNeighboursStillGivesOneModel) {
  if (!fs::exists(kSacreCoeur)) {
    GTEST_SKIP() << kSacreCoeur
                 << " not found (the shared datasets are absent)";
  }
  const fs::path dir = testing::MakeTempDir("internet");
  // Three neighbours of nine: without the repair this gave two models of
  // three images (and one of them collapsed to a single point).
  const nlohmann::json report =
      Reconstruct(dir, "--matcher retrieval --retrieval-k 3");
  ASSERT_EQ(report["models"].size(), 1u) << report["models"].dump(1);
  EXPECT_EQ(report["models"][0]["registered_images"], 10);
  EXPECT_LT(report["models"][0]["mean_reprojection_error_px"].get<double>(),
            0.5);
  EXPECT_GT(
      report["stages"]["matching"]["pairs_from_connectivity_repair"].get<int>(),
      0);
  EXPECT_EQ(report["stages"]["features"]["cameras_in_workspace"], 10);
  for (const auto& m : report["models"]) {
    EXPECT_GE(m["points"].get<int>(), 15 * m["registered_images"].get<int>());
  }
  // With the repair off (--repair-depth 0) the same selection leaves the
  // collection in pieces: the cause, shown. No model of a collapsed
  // adjustment is reported either way.
  const nlohmann::json off = Reconstruct(
      dir / "off", "--matcher retrieval --retrieval-k 3 --repair-depth 0");
  EXPECT_EQ(off["stages"]["matching"]["pairs_from_connectivity_repair"], 0);
  ASSERT_FALSE(off["models"].empty());
  EXPECT_LT(off["models"][0]["registered_images"].get<int>(), 10);
  for (const auto& m : off["models"]) {
    EXPECT_GE(m["points"].get<int>(), 15 * m["registered_images"].get<int>());
  }
  fs::remove_all(dir);
}

// The repair is repeated while it finds new pairs, and every registration
// is seeded whatever ran before in the process (OpenCV's PnP also draws
// from cv::theRNG()): a second run on the finished workspace then has
// nothing left to repair and gives the same model, bit for bit.
TEST(InternetPhotos, RerunOnTheFinishedWorkspaceGivesTheSameModel) {
  if (!fs::exists(kSacreCoeur)) {
    GTEST_SKIP() << kSacreCoeur
                 << " not found (the shared datasets are absent)";
  }
  const fs::path dir = testing::MakeTempDir("internet-rerun");
  const std::string common = "reconstruct " + kSacreCoeur + " -w " +
                             (dir / "ws").string() +
                             " --matcher retrieval --retrieval-k 3 "
                             "--threads 2 --quiet -o ";
  const testing::CommandRun first =
      testing::RunVantage(common + (dir / "first").string());
  ASSERT_EQ(first.exit_code, 0) << first.output;
  const testing::CommandRun again =
      testing::RunVantage(common + (dir / "again").string());
  ASSERT_EQ(again.exit_code, 0) << again.output;
  auto bytes = [](const fs::path& p) {
    std::ifstream in(p, std::ios::binary);
    return std::string(std::istreambuf_iterator<char>(in), {});
  };
  const std::string ply = bytes(dir / "first" / "points.ply");
  ASSERT_FALSE(ply.empty());
  EXPECT_EQ(ply, bytes(dir / "again" / "points.ply"));
  std::ifstream in(dir / "again" / "report.json");
  const nlohmann::json report = nlohmann::json::parse(in);
  EXPECT_EQ(report["models"].size(), 1u);
  fs::remove_all(dir);
}

}  // namespace
}  // namespace vantage
