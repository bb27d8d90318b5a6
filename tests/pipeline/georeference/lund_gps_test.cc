// Lund (29 phone photos with EXIF GPS, ../shared/datasets/lund): with
// `--georeference gps` the model is in metres, its camera centres lie
// within the stated RMS of the GPS fixes (read here again from the EXIF,
// and put in the frame through PROJ from the origin georeference.json
// states), points_projected.ply read by a Python reader that knows nothing
// of Vantage is in UTM zone 33N's range, and `vantage inspect` names the
// frame and the units. Skipped when the shared datasets are absent.
#include <gtest/gtest.h>

#include <cmath>
#include <filesystem>
#include <fstream>
#include <nlohmann/json.hpp>

#include "io/images/image_reader.h"
#include "pipeline/georeference/geodetic_frame.h"
#include "tests/support/vantage_cli.h"

namespace vantage {
namespace {

namespace fs = std::filesystem;

nlohmann::json ReadJson(const std::string& path) {
  std::ifstream in(path);
  return nlohmann::json::parse(in);
}

std::string RunShell(const std::string& command) {
  FILE* pipe = popen((command + " 2>&1").c_str(), "r");
  std::string out;
  char buffer[4096];
  while (pipe && fgets(buffer, sizeof buffer, pipe)) out += buffer;
  if (pipe) pclose(pipe);
  return out;
}

TEST(LundGps, CamerasWithinTheStatedRmsOfTheirFixesInUtm) {
  const std::string images =
      std::string(VANTAGE_SHARED_DATASETS) + "/lund/images";
  if (!fs::exists(images)) {
    GTEST_SKIP() << images << " not found (the shared datasets are absent)";
  }
  const std::string out =
      (fs::path(VANTAGE_TEST_FIXTURES) / "lund-gps").string();
  const testing::CommandRun run =
      testing::RunVantage("reconstruct " + images + " -o " + out +
                          " --georeference gps --overwrite --quiet");
  ASSERT_EQ(run.exit_code, 0) << run.output;
  const nlohmann::json report = ReadJson(out + "/report.json");
  const nlohmann::json& gps = report["georeference"]["gps"];
  const double rms = gps["rms_m"].get<double>();
  const int inliers = gps["inliers"].get<int>();
  std::printf(
      "Lund: %d registered, %d of %d GPS fixes inliers, RMS %.2f m "
      "(horizontal %.2f, vertical %.2f), %.3f m per model unit\n",
      report["images_registered"].get<int>(), inliers,
      gps["registered_with_gps"].get<int>(), rms,
      gps["horizontal_rms_m"].get<double>(),
      gps["vertical_rms_m"].get<double>(),
      gps["metres_per_model_unit"].get<double>());
  EXPECT_GE(report["images_registered"].get<int>(), 25);
  EXPECT_GE(inliers, 20);
  EXPECT_LT(rms, gps["inlier_threshold_m"].get<double>());

  // The centres against the fixes, recomputed from the EXIF.
  const nlohmann::json g = ReadJson(out + "/georeference.json");
  const nlohmann::json& o = g["frame"]["origin"];
  const LocalFrame frame({o["latitude_deg"].get<double>(),
                          o["longitude_deg"].get<double>(),
                          o["height_m"].get<double>()});
  std::set<std::string> inlier_names;
  for (const auto& i : gps["images"]) {
    if (i["inlier"].get<bool>()) inlier_names.insert(i["name"]);
  }
  double sum = 0;
  int n = 0;
  for (const auto& camera : g["cameras"]) {
    const std::string name = camera["name"];
    if (!inlier_names.count(name)) continue;
    const ExifInfo exif = ReadExif(images + "/" + name);
    ASSERT_TRUE(exif.has_gps && exif.has_gps_altitude) << name;
    const Eigen::Vector3d fix = frame.ToEnu(
        {exif.gps_latitude_deg, exif.gps_longitude_deg, exif.gps_altitude_m});
    const Eigen::Vector3d c(camera["enu_m"][0].get<double>(),
                            camera["enu_m"][1].get<double>(),
                            camera["enu_m"][2].get<double>());
    sum += (c - fix).squaredNorm();
    ++n;
  }
  ASSERT_EQ(n, inliers);
  EXPECT_NEAR(std::sqrt(sum / n), rms, 1e-3);
  EXPECT_EQ(g["projected"]["crs"], "EPSG:32633");

  // A reader that knows nothing of Vantage: UTM coordinates, in metres.
  const std::string read =
      RunShell("/usr/bin/python3 " + std::string(VANTAGE_SOURCE_DIR) +
               "/tools/read_projected_ply.py " + out + "/points_projected.ply");
  const nlohmann::json cloud = nlohmann::json::parse(read);
  EXPECT_TRUE(cloud["utm_range"].get<bool>()) << read;
  EXPECT_EQ(cloud["units"], "metre");
  EXPECT_NE(cloud["crs_name"].get<std::string>().find("UTM zone 33N"),
            std::string::npos);
  // Where the photos were taken: the points' median within 300 m of the
  // first photo's EXIF fix in UTM 33N (the street is ~170 m long).
  const ExifInfo first = ReadExif(images + "/01.jpg");
  const Eigen::Vector3d at =
      ProjectedCrs::FromDefinition("EPSG:32633", "test")
          .FromGeodetic({first.gps_latitude_deg, first.gps_longitude_deg, 0});
  EXPECT_NEAR(cloud["median"][0].get<double>(), at.x(), 300) << read;
  EXPECT_NEAR(cloud["median"][1].get<double>(), at.y(), 300) << read;
  EXPECT_GT(at.x(), 3.8e5);  // zone 33N, 1.8 degrees west of 15 E
  EXPECT_NEAR(at.y(), 6.174e6, 1e3);

  // `vantage inspect` names the frame and the units.
  const testing::CommandRun inspect = testing::RunVantage("inspect " + out);
  ASSERT_EQ(inspect.exit_code, 0) << inspect.output;
  EXPECT_NE(inspect.output.find("local east-north-up"), std::string::npos)
      << inspect.output;
  EXPECT_NE(inspect.output.find("metre"), std::string::npos);
  const testing::CommandRun projected =
      testing::RunVantage("inspect " + out + "/points_projected.ply");
  ASSERT_EQ(projected.exit_code, 0) << projected.output;
  EXPECT_NE(projected.output.find("EPSG:32633"), std::string::npos)
      << projected.output;
}

}  // namespace
}  // namespace vantage
