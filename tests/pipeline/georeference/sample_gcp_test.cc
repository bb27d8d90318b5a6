// The embedded sample (fountain-P11, 11 real photos with ground-truth
// cameras in metres) georeferenced end to end by `vantage reconstruct
// --gcp`: control points placed in the ground truth's frame (taken as an
// east-north-up frame at a chosen place) and marked where the true cameras
// see them; the model's camera centres, read from georeference.json, must
// then lie where the ground truth has them, in metres, and the check
// points' residuals be reported. Reuses the sample_radial_model fixture's
// workspace (features and matches), so only the mapper runs.
#include <gtest/gtest.h>

#include <cstdio>
#include <filesystem>
#include <fstream>
#include <nlohmann/json.hpp>

#include "datasets/ground_truth.h"
#include "pipeline/georeference/geodetic_frame.h"
#include "tests/support/vantage_cli.h"

namespace vantage {
namespace {

const std::string kSet =
    std::string(VANTAGE_SOURCE_DIR) + "/datasets/sample/fountain-P11";
const GeodeticPoint kSite{48.2, 16.37, 180.0};  // where we say it stands

// Strecha's world has z down (the cameras' y axes point along +z): east,
// north, up is (x, -y, -z), a proper rotation.
Eigen::Vector3d ToEnu(const Eigen::Vector3d& x) {
  return {x.x(), -x.y(), -x.z()};
}

TEST(SampleGcp, CamerasWhereTheGroundTruthHasThemInMetres) {
  const GroundTruth truth = ReadStrechaGroundTruth(kSet + "/gt");
  const LocalFrame site(kSite);
  const ProjectedCrs utm = ProjectedCrs::UtmAt(kSite);
  // Six points in front of the middle camera, 6-9 m away, marked in every
  // image that sees them (exact pixels, to 0.01 px).
  const GroundTruthCamera& middle = truth.at("0005.jpg");
  const std::string gcp_file = testing::MakeTempDir("sample_gcp") / "gcp.txt";
  {
    std::ofstream out(gcp_file);
    out << "EPSG:" << utm.definition().substr(5) << "\n";
    const double offsets[6][3] = {{-1.5, -1.0, 6},  {1.5, -0.8, 7},
                                  {-1.2, 1.0, 8},   {1.4, 1.2, 9},
                                  {0.2, -0.2, 7.5}, {-0.3, 0.6, 6.5}};
    for (int k = 0; k < 6; ++k) {
      const Eigen::Vector3d in_camera(offsets[k][0], offsets[k][1],
                                      offsets[k][2]);
      const Eigen::Vector3d x =
          middle.pose.world_to_camera.transpose() * in_camera +
          middle.pose.center;
      const Eigen::Vector3d en = utm.FromGeodetic(site.ToGeodetic(ToEnu(x)));
      for (const auto& [name, camera] : truth) {
        const Eigen::Vector3d c =
            camera.pose.world_to_camera * (x - camera.pose.center);
        if (c.z() <= 0) continue;
        const Eigen::Vector3d p = camera.K * c / c.z();
        if (p.x() < 0 || p.y() < 0 || p.x() > camera.width ||
            p.y() > camera.height) {
          continue;
        }
        char line[200];
        std::snprintf(line, sizeof(line), "%.4f %.4f %.4f %.2f %.2f %s gcp%d\n",
                      en.x(), en.y(), en.z(), p.x(), p.y(), name.c_str(),
                      k + 1);
        out << line;
      }
    }
  }
  const std::string out = testing::MakeTempDir("sample_gcp_out") / "model";
  const testing::CommandRun run = testing::RunVantage(
      "reconstruct " + kSet + "/images -o " + out + " -w " +
      std::string(VANTAGE_SAMPLE_MODEL) +
      ".workspace --camera-model RADIAL --refine-intrinsics all --wait "
      "--quiet --gcp " +
      gcp_file + " --gcp-check gcp5,gcp6");
  ASSERT_EQ(run.exit_code, 0) << run.output;

  std::ifstream report_in(out + "/report.json");
  const nlohmann::json report = nlohmann::json::parse(report_in);
  const nlohmann::json& gcp = report["georeference"]["gcp"];
  ASSERT_EQ(gcp["control_points"].size(), 4u) << gcp.dump(2);
  ASSERT_EQ(gcp["check_points"].size(), 2u) << gcp.dump(2);
  std::ifstream g_in(out + "/georeference.json");
  const nlohmann::json g = nlohmann::json::parse(g_in);
  const nlohmann::json& o = g["frame"]["origin"];
  const LocalFrame frame({o["latitude_deg"].get<double>(),
                          o["longitude_deg"].get<double>(),
                          o["height_m"].get<double>()});
  double worst = 0, sum = 0;
  for (const auto& camera : g["cameras"]) {
    const Eigen::Vector3d enu(camera["enu_m"][0].get<double>(),
                              camera["enu_m"][1].get<double>(),
                              camera["enu_m"][2].get<double>());
    const Eigen::Vector3d in_site = site.ToEnu(frame.ToGeodetic(enu));
    const double e =
        (in_site - ToEnu(truth.at(camera["name"]).pose.center)).norm();
    worst = std::max(worst, e);
    sum += e * e;
  }
  const double rms = std::sqrt(sum / g["cameras"].size());
  std::printf(
      "sample --gcp: control RMS %.1f mm, check RMS %.1f mm, camera "
      "centres RMS %.1f mm, worst %.1f mm\n",
      gcp["control_rms_m"].get<double>() * 1e3,
      gcp["check_rms_m"].get<double>() * 1e3, rms * 1e3, worst * 1e3);
  EXPECT_EQ(g["cameras"].size(), 11u);
  EXPECT_LT(worst, 0.05);
  EXPECT_LT(gcp["check_rms_m"].get<double>(), 0.02);
}

}  // namespace
}  // namespace vantage
