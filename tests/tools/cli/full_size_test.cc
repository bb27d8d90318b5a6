// `vantage reconstruct` on the full-size shared datasets, the cases the
// embedded sample cannot show: self-calibration from the fallback focal
// length (fountain-P11 without intrinsics) and a consumer camera's EXIF
// prior with a wide-baseline last image (sceaux-castle). Each test runs
// the whole pipeline (a minute or two on 2 cores) and skips when
// ../shared/datasets is absent.
#include <gtest/gtest.h>

#include <cmath>
#include <filesystem>
#include <fstream>
#include <iostream>
#include <nlohmann/json.hpp>
#include <string>

#include "tests/support/vantage_cli.h"

namespace vantage {
namespace {

namespace fs = std::filesystem;

const std::string kShared = VANTAGE_SHARED_DATASETS;

nlohmann::json ReadReport(const fs::path& out) {
  std::ifstream in(out / "report.json");
  return nlohmann::json::parse(in);
}

// Reconstructs `images` into a scratch folder and returns its report.
nlohmann::json Reconstruct(const std::string& images, const std::string& name,
                           fs::path* dir) {
  *dir = testing::MakeTempDir(name);
  const fs::path out = *dir / "out";
  const testing::CommandRun run = testing::RunVantage(
      "reconstruct " + images + " -o " + out.string() + " --threads 2 --quiet");
  EXPECT_EQ(run.exit_code, 0) << run.output;
  if (run.exit_code != 0) return {};
  return ReadReport(out);
}

TEST(FullSize, FountainWithoutIntrinsicsRefinesTheFocalWithinOnePercent) {
  const std::string set = kShared + "/strecha/fountain-P11";
  if (!fs::exists(set + "/K.txt")) {
    GTEST_SKIP() << set << " not found (the shared datasets are absent)";
  }
  fs::path dir;
  const nlohmann::json report =
      Reconstruct(set + "/images", "fountain_nok", &dir);
  ASSERT_FALSE(report.is_null());
  EXPECT_EQ(report["images_registered"], 11);
  EXPECT_TRUE(report["images_not_registered"].empty())
      << report["images_not_registered"].dump(1);
  ASSERT_EQ(report["models"].size(), 1u);
  const nlohmann::json& camera = report["models"][0]["cameras"][0];
  std::ifstream k(set + "/K.txt");
  double fx = 0;
  k >> fx;
  // The images carry no focal length: the guess is 1.2 * max(w, h), 34%
  // too long; the pairs' fundamental matrices replace it (the check after
  // matching), and BA refines that.
  const nlohmann::json& check =
      report["stages"]["matching"]["focal_calibration"][0];
  EXPECT_NEAR(check["prior_px"].get<double>(), 1.2 * 3072, 1e-6);
  EXPECT_FALSE(check["prior_from_exif"].get<bool>());
  EXPECT_TRUE(check["replaced"].get<bool>()) << check.dump();
  EXPECT_NEAR(check["data_px"].get<double>(), fx, 0.03 * fx) << check.dump();
  EXPECT_NEAR(camera["prior_params"][0].get<double>(),
              check["data_px"].get<double>(), 1e-6);
  const double focal = camera["params"][0];
  std::cout << "fountain-P11 without intrinsics: refined focal " << focal
            << " px, true " << fx << " px (" << 100 * (focal - fx) / fx
            << " %), mean reprojection error "
            << report["mean_reprojection_error_px"] << " px\n";
  EXPECT_LT(std::abs(focal - fx), 0.01 * fx);
  EXPECT_LT(report["mean_reprojection_error_px"].get<double>(), 1.0);
  fs::remove_all(dir);
}

TEST(FullSize, SceauxCastleRegistersEveryImageBelowOnePixel) {
  const std::string set = kShared + "/sceaux-castle";
  if (!fs::exists(set + "/images/100_7110.JPG")) {
    GTEST_SKIP() << set << " not found (the shared datasets are absent)";
  }
  fs::path dir;
  const nlohmann::json report = Reconstruct(set + "/images", "sceaux", &dir);
  ASSERT_FALSE(report.is_null());
  // 100_7110 is the hard one: a wide baseline to every other photo.
  EXPECT_EQ(report["images_registered"], 11);
  EXPECT_TRUE(report["images_not_registered"].empty())
      << report["images_not_registered"].dump(1);
  const double error = report["mean_reprojection_error_px"];
  const nlohmann::json& camera = report["models"][0]["cameras"][0];
  std::cout << "sceaux-castle: " << report["images_registered"]
            << " registered, mean reprojection error " << error << " px, focal "
            << camera["prior_params"][0] << " (EXIF) -> " << camera["params"][0]
            << " px\n";
  EXPECT_LT(error, 1.0);
  // The focal prior came from EXIF, so it was refined, not held.
  EXPECT_TRUE(camera["prior_focal_known"].get<bool>());
  fs::remove_all(dir);
}

}  // namespace
}  // namespace vantage
