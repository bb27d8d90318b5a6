// `vantage inspect` as a user runs it: bad input gives one line and exit
// code 2; a reconstruction folder, a COLMAP model and a comparison give the
// numbers (checked through --json).
#include <gtest/gtest.h>
#include <sys/wait.h>

#include <filesystem>
#include <nlohmann/json.hpp>
#include <numeric>

#include "datasets/synthetic_scene.h"
#include "io/models/colmap_model.h"
#include "io/ply/ply_io.h"
#include "tests/support/temp_dir_test.h"

namespace vantage {
namespace {

namespace fs = std::filesystem;

const std::string kData =
    std::string(VANTAGE_SOURCE_DIR) + "/tests/data/inspect";

struct CommandRun {
  int exit_code;
  std::string out;  // stdout
  std::string err;  // stderr
};

CommandRun RunVantage(const std::string& args, const fs::path& dir) {
  const fs::path err = dir / "stderr.txt";
  const std::string cmd =
      std::string(VANTAGE_BINARY) + " " + args + " 2>" + err.string();
  CommandRun run{-1, "", ""};
  FILE* pipe = popen(cmd.c_str(), "r");
  char buffer[4096];
  while (fgets(buffer, sizeof buffer, pipe)) run.out += buffer;
  const int status = pclose(pipe);
  run.exit_code = WIFEXITED(status) ? WEXITSTATUS(status) : -1;
  run.err = ReadText(err);
  return run;
}

double Total(const nlohmann::json& histogram) {
  double total = 0;
  for (double c : histogram.at("counts")) total += c;
  return total;
}

class InspectCliTest : public TempDirTest {
 protected:
  // Runs inspect on a file holding `bytes`; expects exit 2 and one line
  // naming the file and holding `words`.
  void ExpectBadInput(const std::string& name, const std::string& bytes,
                      const std::string& words) {
    const fs::path path = dir_ / name;
    WriteText(path, bytes);
    const CommandRun run = RunVantage("inspect " + path.string(), dir_);
    EXPECT_EQ(run.exit_code, 2) << run.err;
    EXPECT_EQ(run.out, "");
    const std::string prefix = "vantage: error: " + path.string() + ": ";
    EXPECT_EQ(run.err.rfind(prefix, 0), 0u) << run.err;
    EXPECT_EQ(std::count(run.err.begin(), run.err.end(), '\n'), 1) << run.err;
    EXPECT_NE(run.err.find(words), std::string::npos) << run.err;
  }

  // A reconstruction output folder as `reconstruct` writes it: sparse/ and
  // report.json, with one image's observations moved 5 px.
  fs::path WriteReconstruction(std::string* bad_name) {
    SyntheticSceneOptions o;
    o.num_cameras = 9;
    o.num_points = 500;
    o.model = CameraModelId::kPinhole;
    o.noise_px = 0.3;
    SyntheticScene scene = SynthesizeScene(o);
    Reconstruction model = scene.truth;
    for (auto& [id, image] : model.mutable_images()) {
      image.observations = scene.initial.image(id).observations;
    }
    Image& bad = std::next(model.mutable_images().begin(), 3)->second;
    *bad_name = bad.name;
    for (Observation& obs : bad.observations) obs.xy += Eigen::Vector2d(3, 4);
    const fs::path out = dir_ / "out";
    WriteColmapText(model, (out / "sparse").string());
    nlohmann::json images = nlohmann::json::array();
    for (const auto& [id, image] : model.images()) {
      images.push_back({{"name", image.name},
                        {"position_std", 0.01},
                        {"rotation_std_deg", 0.05}});
    }
    WriteText(
        out / "report.json",
        nlohmann::json({{"models", {{{"images", images}}}},
                        {"images_not_registered", nlohmann::json::array()}})
            .dump());
    return out;
  }
};

const char kCloudHeader[] =
    "ply\nformat ascii 1.0\nelement vertex 3\nproperty float x\n"
    "property float y\nproperty float z\n";

TEST_F(InspectCliTest, TruncatedPly) {
  WritePly(CloudFromReconstruction(ReadColmapText(kData + "/colmap_model")),
           (dir_ / "full.ply").string());
  const std::string full = ReadText(dir_ / "full.ply");
  ExpectBadInput("cut.ply", full.substr(0, full.size() - 100),
                 "truncated PLY data");
  ExpectBadInput("cut_ascii.ply",
                 std::string(kCloudHeader) + "end_header\n0 0 0\n1 1 1\n",
                 "truncated PLY data");
}

TEST_F(InspectCliTest, PlyWithNoVertices) {
  ExpectBadInput("none.ply",
                 "ply\nformat binary_little_endian 1.0\nelement vertex 0\n"
                 "property float x\nproperty float y\nproperty float z\n"
                 "end_header\n",
                 "no vertices");
}

TEST_F(InspectCliTest, PlyWithFacesOnly) {
  ExpectBadInput("faces.ply",
                 "ply\nformat ascii 1.0\nelement vertex 0\nproperty float x\n"
                 "property float y\nproperty float z\nelement face 1\n"
                 "property list uchar int vertex_indices\nend_header\n"
                 "3 0 1 2\n",
                 "faces only");
  ExpectBadInput("faces2.ply",
                 "ply\nformat ascii 1.0\nelement face 1\n"
                 "property list uchar int vertex_indices\nend_header\n"
                 "3 0 1 2\n",
                 "faces only");
}

TEST_F(InspectCliTest, NotAPlyFile) {
  ExpectBadInput("points.ply", "v 0 0 0\nv 1 0 0\n", "not a PLY file");
  ExpectBadInput("odd.ply",
                 "ply\nformat binary_middle_endian 1.0\nend_header\n",
                 "unsupported PLY format");
}

TEST_F(InspectCliTest, MissingPathAndBadOptions) {
  const CommandRun missing =
      RunVantage("inspect " + (dir_ / "nothing").string(), dir_);
  EXPECT_EQ(missing.exit_code, 2);
  EXPECT_NE(missing.err.find("no such file or folder"), std::string::npos);
  const CommandRun size = RunVantage(
      "inspect " + kData + "/colmap_points.ply --render x.png --size 10by10",
      dir_);
  EXPECT_EQ(size.exit_code, 2);
  EXPECT_NE(size.err.find("--size"), std::string::npos) << size.err;
  const CommandRun align =
      RunVantage("inspect " + kData + "/colmap_points.ply --compare " + kData +
                     "/colmap_points.ply --align cameras",
                 dir_);
  EXPECT_EQ(align.exit_code, 2);
  EXPECT_NE(align.err.find("needs two reconstructions"), std::string::npos)
      << align.err;
}

TEST_F(InspectCliTest, ReconstructionFolderNamesTheBadImage) {
  std::string bad;
  const fs::path out = WriteReconstruction(&bad);
  // --plots notes what it wrote on stderr: stdout stays one JSON document.
  const CommandRun run =
      RunVantage("inspect " + out.string() + " --json --plots " +
                     (dir_ / "plots").string(),
                 dir_);
  ASSERT_EQ(run.exit_code, 0) << run.err;
  const nlohmann::json j = nlohmann::json::parse(run.out);
  EXPECT_EQ(j["kind"], "reconstruction");
  const nlohmann::json& rec = j["reconstruction"];
  EXPECT_EQ(rec["registered_images"], 9);
  const Reconstruction model = ReadColmapText((out / "sparse").string());
  EXPECT_EQ(rec["points"], model.points().size());
  EXPECT_EQ(j["cloud"]["points"], model.points().size());
  EXPECT_EQ(rec["observations"], model.NumObservations());
  EXPECT_EQ(Total(rec["track_length_histogram"]), model.points().size());
  EXPECT_EQ(Total(rec["reprojection_error_histogram"]),
            model.NumObservations());
  EXPECT_EQ(Total(j["cloud"]["spacing"]["histogram"]), model.points().size());
  ASSERT_EQ(rec["stand_out"].size(), 1u) << rec["stand_out"].dump();
  EXPECT_EQ(rec["stand_out"][0]["name"], bad);
  EXPECT_DOUBLE_EQ(rec["median_position_std"].get<double>(), 0.01);
  EXPECT_TRUE(fs::exists(dir_ / "plots" / "track_length.png"));

  // The text names it too, with the reason.
  const CommandRun text = RunVantage("inspect " + out.string(), dir_);
  ASSERT_EQ(text.exit_code, 0) << text.err;
  EXPECT_NE(text.out.find(bad + ": mean reprojection error"), std::string::npos)
      << text.out;
}

TEST_F(InspectCliTest, ColmapModelAgainstColmapsPly) {
  const CommandRun run =
      RunVantage("inspect " + kData + "/colmap_model --compare " + kData +
                     "/colmap_points.ply --json --threads 2",
                 dir_);
  ASSERT_EQ(run.exit_code, 0) << run.err;
  const nlohmann::json j = nlohmann::json::parse(run.out);
  EXPECT_EQ(j["reconstruction"]["registered_images"], 11);
  EXPECT_EQ(j["cloud"]["points"], 560);
  EXPECT_TRUE(j["cloud"]["has_colour"].get<bool>());
  const nlohmann::json& c = j["comparison"];
  EXPECT_EQ(c["alignment"], "none");  // the other one is a bare cloud
  EXPECT_EQ(c["path_to_other"]["points"], 560);
  EXPECT_EQ(c["other_to_path"]["points"], 560);
  // COLMAP's PLY holds the same points as floats.
  EXPECT_LT(c["path_to_other"]["max"].get<double>(), 1e-5);
  EXPECT_LT(c["other_to_path"]["max"].get<double>(), 1e-5);
}

TEST_F(InspectCliTest, ModelAgainstItselfAlignedByCameras) {
  const CommandRun run =
      RunVantage("inspect " + kData + "/colmap_model --compare " + kData +
                     "/colmap_model --json",
                 dir_);
  ASSERT_EQ(run.exit_code, 0) << run.err;
  const nlohmann::json c = nlohmann::json::parse(run.out)["comparison"];
  EXPECT_EQ(c["alignment"], "cameras");
  EXPECT_EQ(c["camera_alignment"]["matched_images"], 11);
  EXPECT_NEAR(c["camera_alignment"]["scale"].get<double>(), 1, 1e-9);
  EXPECT_LT(c["path_to_other"]["max"].get<double>(), 1e-4);
}

TEST_F(InspectCliTest, PlotsAreWritten) {
  const fs::path plots = dir_ / "plots";
  const CommandRun run = RunVantage(
      "inspect " + kData + "/colmap_model --plots " + plots.string(), dir_);
  ASSERT_EQ(run.exit_code, 0) << run.err;
  for (const char* name : {"point_spacing.png", "density.png",
                           "track_length.png", "reprojection_error.png"}) {
    EXPECT_GT(fs::file_size(plots / name), 1000u) << name;
  }
}

}  // namespace
}  // namespace vantage
