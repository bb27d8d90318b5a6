// `vantage export-colmap-db` and `import-colmap-db` end to end on the
// embedded sample: COLMAP 3.8's mapper on our exported features and
// matches, our mapper on COLMAP's own database, each model against the
// ground truth; and the inputs both commands refuse. The COLMAP halves
// skip without /usr/bin/colmap.
#include <gtest/gtest.h>
#include <sqlite3.h>
#include <unistd.h>

#include <algorithm>
#include <chrono>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <nlohmann/json.hpp>
#include <sstream>

#include "datasets/evaluation.h"
#include "datasets/ground_truth.h"
#include "io/models/colmap_model.h"
#include "io/workspace/colmap_database.h"
#include "io/workspace/workspace_database.h"
#include "tests/support/vantage_cli.h"

namespace vantage {
namespace {

namespace fs = std::filesystem;
using testing::CommandRun;
using testing::RunVantage;
using testing::ScopedTempDir;

const std::string kSample =
    std::string(VANTAGE_SOURCE_DIR) + "/datasets/sample/fountain-P11";
const std::string kColmap = "/usr/bin/colmap";
// The workspace of the sample_radial_model fixture (tests/CMakeLists.txt).
const std::string kSampleWorkspace =
    std::string(VANTAGE_SAMPLE_MODEL) + ".workspace";

bool HaveColmap() { return access(kColmap.c_str(), X_OK) == 0; }

// Runs a COLMAP command with its output in `log`, within `seconds`.
bool RunColmap(const std::string& args, const fs::path& log, int seconds) {
  const std::string command = "timeout " + std::to_string(seconds) + " " +
                              kColmap + " " + args + " > '" + log.string() +
                              "' 2>&1";
  const int status = std::system(command.c_str());
  if (status != 0) {
    std::ifstream in(log);
    std::stringstream text;
    text << in.rdbuf();
    ADD_FAILURE() << command << " failed:\n" << text.str();
  }
  return status == 0;
}

// Every image of the sample registered, and the pose errors against the
// ground truth, printed. Bounded a little above what our own pipeline gets
// on the sample with self-calibrated intrinsics (`vantage reconstruct`
// without --intrinsics: median 0.19 deg, 0.04 % of the extent; README
// "COLMAP databases"), so that a model of the same quality passes and a
// wrong mapping of keypoints, pairs or cameras (degrees, percents) fails.
PoseEvaluation EvaluateSampleModel(const Reconstruction& model,
                                   const std::string& who) {
  EXPECT_EQ(model.images().size(), 11u) << who;
  std::map<std::string, GroundTruthPose> truth;
  for (const auto& [name, gt] : ReadStrechaGroundTruth(kSample + "/gt")) {
    truth[name] = gt.pose;
  }
  const std::optional<PoseEvaluation> eval =
      EvaluatePoses(RegisteredPosesByName(model), truth);
  EXPECT_TRUE(eval.has_value()) << who;
  if (!eval) return {};
  std::cout << who << ": " << model.images().size() << " images, "
            << model.points().size() << " points, median rotation error "
            << eval->median_rotation_deg << " deg (max "
            << eval->max_rotation_deg << "), median position error "
            << 100 * eval->median_position / eval->scene_extent
            << " % of the extent (max "
            << 100 * eval->max_position / eval->scene_extent << " %)\n";
  EXPECT_TRUE(eval->missing.empty()) << who;
  EXPECT_LT(eval->median_rotation_deg, 0.25) << who;
  EXPECT_LT(eval->median_position, 0.005 * eval->scene_extent) << who;
  return *eval;
}

double SecondsSince(std::chrono::steady_clock::time_point start) {
  return std::chrono::duration<double>(std::chrono::steady_clock::now() - start)
      .count();
}

// The error is one line naming `file`, exit code 2.
void ExpectOneLineError(const CommandRun& run, const std::string& file,
                        const std::string& problem) {
  EXPECT_EQ(run.exit_code, 2) << run.output;
  EXPECT_NE(run.output.find(file), std::string::npos) << run.output;
  EXPECT_NE(run.output.find(problem), std::string::npos) << run.output;
  EXPECT_EQ(std::count(run.output.begin(), run.output.end(), '\n'), 1)
      << run.output;
}

TEST(ColmapDatabaseCli, ColmapMapperRegistersTheSampleFromOurExport) {
  if (!HaveColmap()) GTEST_SKIP() << kColmap << " not installed";
  ASSERT_TRUE(fs::exists(kSampleWorkspace + "/database.db"))
      << "the sample_radial_model fixture did not run";
  ScopedTempDir dir("colmap-export");
  const fs::path db = dir.path() / "database.db";
  const CommandRun run =
      RunVantage("export-colmap-db " + kSampleWorkspace + " -o " + db.string());
  ASSERT_EQ(run.exit_code, 0) << run.output;
  std::cout << run.output;
  // COLMAP's mapper straight on the file: no matcher ran, so every
  // correspondence it uses is one of our verified inliers.
  fs::create_directories(dir.path() / "sparse");
  const auto start = std::chrono::steady_clock::now();
  ASSERT_TRUE(RunColmap(
      "mapper --database_path " + db.string() + " --image_path " + kSample +
          "/images --output_path " + (dir.path() / "sparse").string() +
          " --Mapper.num_threads 2",
      dir.path() / "mapper.log", 300));
  std::cout << "colmap mapper: " << SecondsSince(start) << " s\n";
  ASSERT_TRUE(fs::exists(dir.path() / "sparse/0/images.bin"));
  EXPECT_FALSE(fs::exists(dir.path() / "sparse/1")) << "more than one model";
  fs::create_directories(dir.path() / "txt");
  ASSERT_TRUE(RunColmap("model_converter --input_path " +
                            (dir.path() / "sparse/0").string() +
                            " --output_path " + (dir.path() / "txt").string() +
                            " --output_type TXT",
                        dir.path() / "convert.log", 60));
  EvaluateSampleModel(ReadColmapText((dir.path() / "txt").string()),
                      "colmap mapper on our export");
}

TEST(ColmapDatabaseCli, OurMapperRegistersTheSampleFromColmapsDatabase) {
  if (!HaveColmap()) GTEST_SKIP() << kColmap << " not installed";
  ScopedTempDir dir("colmap-import");
  const fs::path db = dir.path() / "database.db";
  // COLMAP's own database of the sample, one thread, no GPU: one camera
  // for the folder (the photos carry no EXIF), as a user would set it.
  // At most 1,024 SIFT locations from the image's own octave up (COLMAP's
  // default of 8,192 from the doubled image takes minutes to match on one
  // thread): ~9 s of extraction and ~12 s of matching here.
  const auto start = std::chrono::steady_clock::now();
  ASSERT_TRUE(RunColmap("feature_extractor --database_path " + db.string() +
                            " --image_path " + kSample +
                            "/images --ImageReader.single_camera 1 "
                            "--SiftExtraction.use_gpu 0 "
                            "--SiftExtraction.num_threads 1 "
                            "--SiftExtraction.max_num_features 1024 "
                            "--SiftExtraction.first_octave 0",
                        dir.path() / "extract.log", 300));
  const double extraction = SecondsSince(start);
  ASSERT_TRUE(RunColmap("exhaustive_matcher --database_path " + db.string() +
                            " --SiftMatching.use_gpu 0 "
                            "--SiftMatching.num_threads 1",
                        dir.path() / "match.log", 300));
  std::cout << "colmap: feature_extractor " << extraction
            << " s, exhaustive_matcher " << SecondsSince(start) - extraction
            << " s (one thread each)\n";

  const fs::path workspace = dir.path() / "workspace";
  const CommandRun import =
      RunVantage("import-colmap-db " + db.string() + " -w " +
                 workspace.string() + " --images " + kSample + "/images");
  ASSERT_EQ(import.exit_code, 0) << import.output;
  std::cout << import.output;
  const fs::path out = dir.path() / "out";
  const CommandRun map =
      RunVantage("map " + kSample + "/images -w " + workspace.string() +
                 " -o " + out.string() + " --quiet");
  ASSERT_EQ(map.exit_code, 0) << map.output;
  EvaluateSampleModel(ReadColmapText((out / "sparse").string()),
                      "our mapper on COLMAP's database");
  // Nothing of ours was extracted or matched: the stages kept COLMAP's.
  std::ifstream in(out / "report.json");
  const nlohmann::json report = nlohmann::json::parse(in);
  EXPECT_EQ(report["stages"]["features"]["images_extracted"], 0);
  EXPECT_EQ(report["stages"]["matching"]["pairs_tried"], 0);
  EXPECT_GT(report["stages"]["matching"]["pairs_verified"].get<int>(), 10);
  std::ifstream ws_in(workspace / "report.json");
  const nlohmann::json ws_report = nlohmann::json::parse(ws_in);
  EXPECT_EQ(ws_report["import_colmap_db"]["images"], 11);
  EXPECT_EQ(ws_report["import_colmap_db"]["user_version"], 3800);
}

enum class PairKind { kVerified, kUnverified, kIndexPastTheKeypoints };

// A minimal valid COLMAP database of two images, for the error paths.
std::string SmallDatabase(const fs::path& dir, PairKind kind) {
  const bool verified = kind != PairKind::kUnverified;
  const std::string path = (dir / "small.db").string();
  ColmapDatabaseWriter out(path, false);
  Camera camera;
  camera.camera_id = 1;
  camera.model = CameraModelId::kSimpleRadial;
  camera.width = 100;
  camera.height = 100;
  camera.params = {120, 50, 50, 0};
  out.WriteCamera(camera, false);
  std::vector<Keypoint> keypoints(30);
  for (int i = 0; i < 30; ++i) keypoints[i].x = keypoints[i].y = i + 0.5f;
  for (ImageId id : {1u, 2u}) {
    out.WriteImage({id, std::to_string(id) + ".jpg", 1});
    out.WriteKeypoints(id, keypoints);
  }
  ColmapDbTwoViewGeometry g;
  g.image_id1 = 1;
  g.image_id2 = 2;
  g.config = verified ? 3 : 1;
  if (verified) {
    for (uint32_t i = 0; i < 30; ++i) g.inlier_matches.push_back({i, i});
  }
  if (kind == PairKind::kIndexPastTheKeypoints) g.inlier_matches[0].idx2 = 99;
  out.WriteTwoViewGeometry(g);
  out.Commit();
  return path;
}

void RawExec(const std::string& path, const std::string& sql) {
  sqlite3* db = nullptr;
  ASSERT_EQ(sqlite3_open(path.c_str(), &db), SQLITE_OK);
  ASSERT_EQ(sqlite3_exec(db, sql.c_str(), nullptr, nullptr, nullptr),
            SQLITE_OK);
  sqlite3_close(db);
}

TEST(ColmapDatabaseCli, ImportRefusesOtherFilesAndWritesNothing) {
  ScopedTempDir dir("colmap-import-errors");
  const fs::path workspace = dir.path() / "workspace";
  // Not SQLite at all.
  const std::string text = (dir.path() / "notes.db").string();
  std::ofstream(text) << std::string(300, 'x');
  ExpectOneLineError(
      RunVantage("import-colmap-db " + text + " -w " + workspace.string()),
      text, "not a COLMAP database");
  // Another schema: no two_view_geometries (e.g. a COLMAP older than 3.8
  // never opened by it, or another program's file).
  const std::string other = SmallDatabase(dir.path(), PairKind::kVerified);
  RawExec(other, "DROP TABLE two_view_geometries");
  ExpectOneLineError(
      RunVantage("import-colmap-db " + other + " -w " + workspace.string()),
      other, "not COLMAP 3.8's database schema: no table two_view_geometries");
  fs::remove(other);
  // Valid, but nothing verified: no workspace either (its staging folder
  // is removed).
  const std::string unverified =
      SmallDatabase(dir.path(), PairKind::kUnverified);
  ExpectOneLineError(RunVantage("import-colmap-db " + unverified + " -w " +
                                workspace.string()),
                     unverified, "no verified image pairs");
  fs::remove(unverified);
  // A match past an image's keypoints.
  const std::string bad_index =
      SmallDatabase(dir.path(), PairKind::kIndexPastTheKeypoints);
  ExpectOneLineError(
      RunVantage("import-colmap-db " + bad_index + " -w " + workspace.string()),
      bad_index, "keypoint index 99 past the image's 30");
  // An image missing from --images.
  ExpectOneLineError(
      RunVantage("import-colmap-db " + bad_index + " -w " + workspace.string() +
                 " --images " + kSample + "/images"),
      kSample + "/images", "no image 1.jpg");
  std::vector<std::string> left;
  for (const auto& entry : fs::directory_iterator(dir.path())) {
    left.push_back(entry.path().filename().string());
  }
  std::sort(left.begin(), left.end());
  EXPECT_EQ(left, (std::vector<std::string>{"notes.db", "small.db"}));
}

// hloc's kind of database: keypoints and verified matches, no
// descriptors. The workspace holds them, and the matching stage keeps the
// imported pair instead of matching (it could not: no descriptors).
TEST(ColmapDatabaseCli, ImportsADatabaseWithoutDescriptors) {
  ScopedTempDir dir("colmap-import-hloc");
  const std::string db = SmallDatabase(dir.path(), PairKind::kVerified);
  const fs::path workspace = dir.path() / "workspace";
  const CommandRun import = RunVantage("import-colmap-db " + db + " -w " +
                                       workspace.string() + " --quiet");
  ASSERT_EQ(import.exit_code, 0) << import.output;
  {
    WorkspaceDatabase ws(workspace.string(),
                         WorkspaceDatabase::OpenMode::kExisting);
    const std::vector<WorkspaceImage> images = ws.ReadImages();
    ASSERT_EQ(images.size(), 2u);
    EXPECT_EQ(images[1].name, "2.jpg");
    EXPECT_EQ(images[1].num_keypoints, 30);
    EXPECT_EQ(ws.ReadDescriptors(images[0].image_id).rows(), 0);
    const std::vector<PairSummary> pairs = ws.ReadPairSummaries();
    ASSERT_EQ(pairs.size(), 1u);
    EXPECT_EQ(pairs[0].type, TwoViewGeometryType::kUncalibrated);
    EXPECT_EQ(pairs[0].num_inliers, 30);
    EXPECT_TRUE(ws.ReadMeta("imported_from").has_value());
  }
  const CommandRun match = RunVantage("match -w " + workspace.string());
  EXPECT_EQ(match.exit_code, 0) << match.output;
  EXPECT_NE(match.output.find("were imported"), std::string::npos)
      << match.output;
  // And back out: our export of it is COLMAP's schema again.
  const CommandRun out =
      RunVantage("export-colmap-db " + workspace.string() + " -o " +
                 (dir.path() / "again.db").string());
  ASSERT_EQ(out.exit_code, 0) << out.output;
  ColmapDatabaseReader again((dir.path() / "again.db").string());
  EXPECT_EQ(again.ReadImages().size(), 2u);
  EXPECT_FALSE(again.ReadDescriptors(1).has_value() &&
               again.ReadDescriptors(1)->rows() > 0);
}

TEST(ColmapDatabaseCli, ExportRefusesAWorkspaceWithoutMatches) {
  ScopedTempDir dir("colmap-export-errors");
  const fs::path workspace = dir.path() / "workspace";
  {
    WorkspaceDatabase db(workspace.string(),
                         WorkspaceDatabase::OpenMode::kCreate);
    WorkspaceCamera camera;
    camera.camera.camera_id = 1;
    camera.camera.model = CameraModelId::kSimpleRadial;
    camera.camera.width = 100;
    camera.camera.height = 100;
    camera.camera.params = {120, 50, 50, 0};
    camera.grouping_key = "test";
    ImageFeatures features;
    features.keypoints.resize(5);
    features.descriptors.resize(5, 128);
    features.descriptors.setZero();
    WorkspaceImage image;
    image.camera_id = 1;
    image.width = image.height = 100;
    image.exif_json = "{}";
    image.name = "a.jpg";
    db.AddImage(&camera, image, features);
    image.name = "b.jpg";
    db.AddImage(nullptr, image, features);
  }
  const fs::path out = dir.path() / "database.db";
  ExpectOneLineError(RunVantage("export-colmap-db " + workspace.string() +
                                " -o " + out.string()),
                     workspace.string(), "no verified image pairs to export");
  EXPECT_FALSE(fs::exists(out));
  // Not a workspace at all.
  ExpectOneLineError(
      RunVantage("export-colmap-db " + (dir.path() / "none").string() + " -o " +
                 out.string()),
      (dir.path() / "none").string(), "");
  EXPECT_FALSE(fs::exists(out));
}

}  // namespace
}  // namespace vantage
