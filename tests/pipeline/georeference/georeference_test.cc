// Georeferencing on a synthetic street scene whose world frame is a true
// east-north-up frame at a known place: ground control points known
// exactly, marked with the scene's pixel noise, give residuals at the
// level that noise predicts; GPS fixes with phone-like noise place the
// cameras within the fit's stated RMS. Also the files beside the model,
// read back by a Python reader that knows nothing of Vantage.
#include "pipeline/georeference/georeference.h"

#include <gtest/gtest.h>

#include <Eigen/Geometry>
#include <cstdio>
#include <fstream>
#include <nlohmann/json.hpp>
#include <random>

#include "datasets/synthetic_scene.h"
#include "io/ply/ply_io.h"
#include "pipeline/base/error.h"
#include "pipeline/georeference/georeference_outputs.h"
#include "pipeline/sfm/model_alignment.h"
#include "tests/support/temp_dir.h"

namespace vantage {
namespace {

const GeodeticPoint kSite{55.7, 13.2, 50.0};  // the scene's world origin
constexpr double kNoisePx = 0.5;
constexpr double kFocal = 800;

SyntheticScene Scene() {
  SyntheticSceneOptions o;
  o.num_cameras = 16;
  o.num_points = 1500;
  o.model = CameraModelId::kPinhole;
  o.noise_px = kNoisePx;
  o.focal = kFocal;
  o.corner_distortion_px = 0;
  o.camera_spacing = 2;
  o.seed = 7;
  return SynthesizeScene(o);
}

// The mapper's arbitrary frame: the truth moved by some similarity.
Reconstruction InMapperFrame(const Reconstruction& world) {
  Similarity3 s;
  s.scale = 0.13;
  s.rotation = Eigen::AngleAxisd(2.1, Eigen::Vector3d(1, 2, 3).normalized())
                   .toRotationMatrix();
  s.translation = {3, -1, 0.5};
  Reconstruction model = world;
  ApplySimilarity(s, &model);
  return model;
}

struct SyntheticGcp {
  std::string name;
  Eigen::Vector3d enu;  // in the scene's world frame
  std::vector<std::pair<std::string, Eigen::Vector2d>> marks;
};

// GCPs in front of every other camera at 10-18 m, up and down, each marked
// (with the scene's pixel noise) in every image it falls into.
std::vector<SyntheticGcp> MakeGcps(const Reconstruction& truth) {
  std::mt19937 rng(11);
  std::normal_distribution<double> noise(0, kNoisePx);
  std::vector<SyntheticGcp> out;
  std::vector<const Image*> images;
  for (const auto& [id, image] : truth.images()) images.push_back(&image);
  for (int k = 0; k < 7; ++k) {
    const Image& at = *images[1 + 2 * k];
    // Near and far, low and high in turn: points along one line would
    // leave the rotation about it to their few millimetres of noise.
    static const double kDepth[] = {10, 18, 12, 16, 11, 17, 14};
    static const double kDown[] = {0.5, -2, 1, -1.5, 0.5, -2, 0};
    const Eigen::Vector3d in_camera((k % 2 ? 2.0 : -2.5), kDown[k], kDepth[k]);
    SyntheticGcp g;
    g.name = "gcp" + std::to_string(k + 1);
    g.enu =
        at.pose.Rotation().transpose() * (in_camera - at.pose.Translation());
    for (const Image* image : images) {
      const Camera& camera = truth.camera(image->camera_id);
      const auto p = truth.Project(*image, g.enu);
      if (!p || p->x() < 0 || p->y() < 0 || p->x() > camera.width ||
          p->y() > camera.height) {
        continue;
      }
      g.marks.emplace_back(image->name,
                           *p + Eigen::Vector2d(noise(rng), noise(rng)));
    }
    out.push_back(g);
  }
  return out;
}

// gcp_list.txt in UTM 33N, coordinates to 0.1 mm.
std::string WriteGcpFile(const std::vector<SyntheticGcp>& gcps,
                         const std::string& path) {
  const LocalFrame site(kSite);
  const ProjectedCrs utm = ProjectedCrs::UtmAt(kSite);
  std::ofstream out(path);
  out << "WGS84 UTM 33N\n";
  char line[256];
  for (const SyntheticGcp& g : gcps) {
    const Eigen::Vector3d en = utm.FromGeodetic(site.ToGeodetic(g.enu));
    for (const auto& [image, pixel] : g.marks) {
      std::snprintf(line, sizeof(line), "%.4f %.4f %.4f %.3f %.3f %s %s\n",
                    en.x(), en.y(), en.z(), pixel.x(), pixel.y(), image.c_str(),
                    g.name.c_str());
      out << line;
    }
  }
  return path;
}

GeoreferenceImages NamesOf(const Reconstruction& model) {
  GeoreferenceImages images;
  images.folder = "synthetic";
  for (const auto& [id, image] : model.images()) {
    images.names.push_back(image.name);
  }
  return images;
}

// A centre of `model` (in `frame`) in the scene's world frame.
Eigen::Vector3d InSiteFrame(const LocalFrame& frame,
                            const Eigen::Vector3d& enu) {
  return LocalFrame(kSite).ToEnu(frame.ToGeodetic(enu));
}

TEST(GcpGeoreference, ResidualsAtThePixelNoiseLevel) {
  const SyntheticScene scene = Scene();
  const std::vector<SyntheticGcp> gcps = MakeGcps(scene.truth);
  for (const SyntheticGcp& g : gcps) ASSERT_GE(g.marks.size(), 3u) << g.name;
  testing::ScopedTempDir dir("gcp");
  GeoreferenceOptions options;
  options.method = GeoreferenceMethod::kGcp;
  options.gcp_file = WriteGcpFile(gcps, dir.Sub("gcp_list.txt"));
  options.gcp_checks = {"gcp3", "gcp6"};
  options.refine_intrinsics = IntrinsicsRefinement::kNone;
  // The scene's noisy observations in the mapper's frame.
  Reconstruction model = InMapperFrame(scene.initial);
  const PreparedGeoreference prepared =
      PrepareGeoreference(options, NamesOf(model));
  const nlohmann::json report = Georeference(prepared, &model);
  const nlohmann::json& gcp = report["gcp"];
  ASSERT_EQ(gcp["control_points"].size(), 5u) << report.dump(2);
  ASSERT_EQ(gcp["check_points"].size(), 2u) << report.dump(2);

  // The noise level: a point triangulated at depth d from n marks of
  // sigma s pixels is off by about s d / f / sqrt(n) per axis: at 10-18 m,
  // 0.5 px, f = 800 and 4-8 marks, 2-5 mm, so 3-8 mm in 3D.
  const double per_axis_mm = kNoisePx * 14.0 / kFocal / std::sqrt(6.0) * 1e3;
  const double expected_3d_mm = per_axis_mm * std::sqrt(3.0);
  const double control_mm = gcp["control_rms_m"].get<double>() * 1e3;
  const double check_mm = gcp["check_rms_m"].get<double>() * 1e3;
  std::printf(
      "GCP noise level %.1f mm (3D); control RMS %.1f mm, check RMS "
      "%.1f mm\n",
      expected_3d_mm, control_mm, check_mm);
  EXPECT_LT(control_mm, 3 * expected_3d_mm);
  EXPECT_LT(check_mm, 3 * expected_3d_mm);
  EXPECT_GT(check_mm, 0.1 * expected_3d_mm);  // noise was put in
  for (const auto& p : gcp["check_points"]) {
    EXPECT_LT(p["residual_m"].get<double>(), 4 * expected_3d_mm / 1e3)
        << p.dump();
  }

  // The cameras in metres, where the truth has them.
  double worst = 0;
  for (const auto& [id, image] : model.images()) {
    const Eigen::Vector3d c = InSiteFrame(*prepared.frame, image.pose.Center());
    worst = std::max(worst, (c - scene.truth.image(id).pose.Center()).norm());
  }
  // The cameras stand 10-18 m from the five control points, a lever of a
  // few times their spread: their error is a few times the points' noise
  // (measured: 2.5 cm at worst).
  EXPECT_LT(worst, 5 * expected_3d_mm / 1e3) << "worst camera centre error, m";
}

TEST(GcpGeoreference, OutputsReadByAReaderThatKnowsNothingOfVantage) {
  const SyntheticScene scene = Scene();
  testing::ScopedTempDir dir("gcp_out");
  GeoreferenceOptions options;
  options.method = GeoreferenceMethod::kGcp;
  options.gcp_file = WriteGcpFile(MakeGcps(scene.truth), dir.Sub("gcp.txt"));
  Reconstruction model = InMapperFrame(scene.initial);
  const PreparedGeoreference prepared =
      PrepareGeoreference(options, NamesOf(model));
  Georeference(prepared, &model);
  WriteGeoreferenceOutputs(prepared, model, dir.path().string());

  // Ours: double coordinates held to a millimetre through the offset.
  const PointCloud cloud = ReadPly(dir.Sub(kProjectedPlyName));
  ASSERT_EQ(cloud.xyz.size(), model.points().size());
  EXPECT_GT(cloud.offset.y(), 6e6);
  const Eigen::Vector3d first_enu = model.points().begin()->second.xyz;
  const Eigen::Vector3d first =
      prepared.crs->FromGeodetic(prepared.frame->ToGeodetic(first_enu));
  EXPECT_LT((cloud.xyz[0].cast<double>() + cloud.offset - first).norm(), 1e-3);

  // Python and NumPy only: the header, the doubles, the WKT.
  const std::string command =
      "/usr/bin/python3 " + std::string(VANTAGE_SOURCE_DIR) +
      "/tools/read_projected_ply.py " + dir.Sub(kProjectedPlyName) + " 2>&1";
  FILE* pipe = popen(command.c_str(), "r");
  ASSERT_NE(pipe, nullptr);
  std::string output;
  char buffer[4096];
  while (fgets(buffer, sizeof buffer, pipe)) output += buffer;
  ASSERT_EQ(pclose(pipe), 0) << output;
  const nlohmann::json read = nlohmann::json::parse(output);
  EXPECT_EQ(read["points"].get<size_t>(), model.points().size());
  EXPECT_NE(read["crs_name"].get<std::string>().find("UTM zone 33N"),
            std::string::npos);
  EXPECT_EQ(read["units"], "metre");
  EXPECT_NEAR(read["first"][0].get<double>(), first.x(), 1e-6);
  EXPECT_NEAR(read["first"][1].get<double>(), first.y(), 1e-6);
  EXPECT_NEAR(read["first"][2].get<double>(), first.z(), 1e-6);
  EXPECT_TRUE(read["utm_range"].get<bool>()) << output;

  // georeference.json states the frame and its origin.
  std::ifstream in(dir.Sub("georeference.json"));
  const nlohmann::json g = nlohmann::json::parse(in);
  EXPECT_EQ(g["frame"]["units"], "metre");
  EXPECT_NEAR(g["frame"]["origin"]["latitude_deg"].get<double>(),
              kSite.latitude_deg, 0.01);
  EXPECT_EQ(g["projected"]["crs"], "EPSG:32633");
}

// Cameras walked over a 200 x 120 m site at eye height, looking about.
Reconstruction SiteCameras(int n) {
  std::mt19937 rng(9);
  std::uniform_real_distribution<double> uniform(0, 1);
  Reconstruction world;
  Camera camera;
  camera.model = CameraModelId::kPinhole;
  camera.width = 1024;
  camera.height = 768;
  camera.params = {kFocal, kFocal, 512, 384};
  const CameraId camera_id = world.AddCamera(camera);
  for (int i = 0; i < n; ++i) {
    Image image;
    image.name = "site_" + std::to_string(i + 1);
    image.camera_id = camera_id;
    const Eigen::Vector3d centre(200 * uniform(rng), 120 * uniform(rng), 1.6);
    const Eigen::Matrix3d r =
        Eigen::AngleAxisd(6.28 * uniform(rng), Eigen::Vector3d::UnitY())
            .toRotationMatrix() *
        Eigen::AngleAxisd(M_PI / 2, Eigen::Vector3d::UnitX())
            .toRotationMatrix();
    image.pose = Pose::FromRotationTranslation(r, -r * centre);
    world.AddImage(image);
  }
  return world;
}

TEST(GpsGeoreference, CamerasWithinTheStatedRmsOfTheirFixes) {
  // Fixes of the true centres with 2 m horizontal and 3 m vertical noise,
  // rounded as a phone rounds (1e-5 degrees, whole metres), one 60 m off.
  std::mt19937 rng(3);
  std::normal_distribution<double> normal(0, 1);
  const LocalFrame site(kSite);
  const Reconstruction world = SiteCameras(20);
  GeoreferenceImages images = NamesOf(world);
  std::string multipath;
  for (const auto& [id, image] : world.images()) {
    Eigen::Vector3d enu =
        image.pose.Center() +
        Eigen::Vector3d(2 * normal(rng), 2 * normal(rng), 3 * normal(rng));
    if (multipath.empty()) {
      enu.x() += 60;
      multipath = image.name;
    }
    GeodeticPoint g = site.ToGeodetic(enu);
    g.latitude_deg = std::round(g.latitude_deg * 1e5) / 1e5;
    g.longitude_deg = std::round(g.longitude_deg * 1e5) / 1e5;
    g.height_m = std::round(g.height_m);
    images.gps[image.name] = g;
  }
  GeoreferenceOptions options;
  options.method = GeoreferenceMethod::kGps;
  Reconstruction model = InMapperFrame(world);
  const PreparedGeoreference prepared = PrepareGeoreference(options, images);
  const nlohmann::json report = Georeference(prepared, &model);
  const nlohmann::json& gps = report["gps"];
  EXPECT_EQ(gps["inliers"].get<int>(), 19) << gps.dump(2);
  const double rms = gps["rms_m"].get<double>();
  // The cameras where the fixes say, within the RMS the report states.
  double sum = 0;
  int n = 0;
  for (const auto& [id, image] : model.images()) {
    if (image.name == multipath) continue;
    const Eigen::Vector3d fix = prepared.gps_enu.at(image.name);
    sum += (image.pose.Center() - fix).squaredNorm();
    ++n;
  }
  EXPECT_NEAR(std::sqrt(sum / n), rms, 1e-6);
  EXPECT_GT(rms, 2.5);  // the noise put in: ~4.1 m 3D
  EXPECT_LT(rms, 6);
  // And where the truth has them, in metres, to a few metres (the noise
  // averaged over 19 fixes; the flat site's tilt the least determined).
  double worst = 0;
  for (const auto& [id, image] : model.images()) {
    const Eigen::Vector3d c = InSiteFrame(*prepared.frame, image.pose.Center());
    worst = std::max(worst, (c - world.image(id).pose.Center()).norm());
  }
  EXPECT_LT(worst, 5.0);
  const double metres_per_unit = gps["metres_per_model_unit"].get<double>();
  EXPECT_NEAR(metres_per_unit * 0.13, 1.0, 0.05);
}

TEST(GpsGeoreference, TooFewFixesIsAnErrorBeforeAnything) {
  const SyntheticScene scene = Scene();
  GeoreferenceImages images = NamesOf(scene.truth);
  images.gps["synthetic_1"] = kSite;
  images.gps["synthetic_2"] = kSite;
  GeoreferenceOptions options;
  options.method = GeoreferenceMethod::kGps;
  try {
    PrepareGeoreference(options, images);
    FAIL();
  } catch (const InputError& e) {
    EXPECT_NE(std::string(e.what()).find("2 of 16 images carry an EXIF GPS"),
              std::string::npos)
        << e.what();
  }
}

}  // namespace
}  // namespace vantage
