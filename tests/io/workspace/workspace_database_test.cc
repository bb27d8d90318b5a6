#include "io/workspace/workspace_database.h"

#include <gtest/gtest.h>
#include <sqlite3.h>
#include <stdlib.h>

#include <filesystem>
#include <fstream>
#include <random>
#include <string>

#include "io/workspace/workspace_report.h"
#include "pipeline/base/error.h"
#include "tests/support/temp_dir.h"

namespace vantage {
namespace {

namespace fs = std::filesystem;

using TempDir = testing::ScopedTempDir;

// Runs SQL on a database with the plain C API, independently of our wrapper.
void RawExec(const std::string& path, const std::string& sql) {
  sqlite3* db = nullptr;
  ASSERT_EQ(sqlite3_open(path.c_str(), &db), SQLITE_OK);
  char* error = nullptr;
  const int code = sqlite3_exec(db, sql.c_str(), nullptr, nullptr, &error);
  const std::string message = error != nullptr ? error : "";
  sqlite3_free(error);
  sqlite3_close(db);
  ASSERT_EQ(code, SQLITE_OK) << message;
}

ImageFeatures RandomFeatures(int n, unsigned seed) {
  std::mt19937 rng(seed);
  std::uniform_real_distribution<float> coord(0, 3000);
  std::uniform_int_distribution<int> byte(0, 255);
  ImageFeatures f;
  for (int i = 0; i < n; ++i) {
    Keypoint k;
    k.x = coord(rng);
    k.y = coord(rng);
    k.scale = coord(rng) / 100;
    k.orientation = coord(rng) / 1000 - 1.5f;
    k.color = {static_cast<uint8_t>(byte(rng)), static_cast<uint8_t>(byte(rng)),
               static_cast<uint8_t>(byte(rng))};
    f.keypoints.push_back(k);
  }
  f.descriptors.resize(n, 128);
  for (int i = 0; i < f.descriptors.size(); ++i) {
    f.descriptors.data()[i] = static_cast<uint8_t>(byte(rng));
  }
  return f;
}

WorkspaceCamera MakeCamera(CameraId id) {
  WorkspaceCamera c;
  c.camera.camera_id = id;
  c.camera.model = CameraModelId::kSimpleRadial;
  c.camera.width = 3072;
  c.camera.height = 2048;
  c.camera.params = {2759.48, 1536.25, 1024.5, -0.01};
  c.prior_focal_length = true;
  c.grouping_key = "Make|Model|5.8|3072x2048";
  return c;
}

WorkspaceImage MakeImage(const std::string& name, CameraId camera_id) {
  WorkspaceImage image;
  image.name = name;
  image.camera_id = camera_id;
  image.width = 3072;
  image.height = 2048;
  image.exif_json = R"({"make":"Make","model":"Model"})";
  return image;
}

TwoViewGeometry MakeGeometry() {
  TwoViewGeometry g;
  g.type = TwoViewGeometryType::kCalibrated;
  g.inlier_matches = {{0, 1}, {5, 3}, {4000000000u, 7}};
  g.E = Eigen::Matrix3d::Random();
  g.F = Eigen::Matrix3d::Random();
  g.H = Eigen::Matrix3d::Random();
  g.R = Eigen::Matrix3d::Random();  // any numbers: the layout is tested
  g.t = Eigen::Vector3d(0.1, -0.2, 0.97);
  g.has_relative_pose = true;
  g.num_inliers_E = 3;
  g.num_inliers_F = 4;
  g.num_inliers_H = 1;
  g.triangulation_angle_deg = 4.25;
  return g;
}

void ExpectSameFeatures(const std::vector<Keypoint>& keypoints,
                        const Descriptors& descriptors,
                        const ImageFeatures& expected) {
  ASSERT_EQ(keypoints.size(), expected.keypoints.size());
  for (size_t i = 0; i < keypoints.size(); ++i) {
    EXPECT_EQ(keypoints[i].x, expected.keypoints[i].x);
    EXPECT_EQ(keypoints[i].y, expected.keypoints[i].y);
    EXPECT_EQ(keypoints[i].scale, expected.keypoints[i].scale);
    EXPECT_EQ(keypoints[i].orientation, expected.keypoints[i].orientation);
    EXPECT_EQ(keypoints[i].color, expected.keypoints[i].color);
  }
  EXPECT_TRUE(descriptors == expected.descriptors);
}

TEST(PairId, FollowsColmapAndIgnoresOrder) {
  EXPECT_EQ(PairIdFromImageIds(1, 2), 2147483649u);
  EXPECT_EQ(PairIdFromImageIds(7, 3), PairIdFromImageIds(3, 7));
  const auto [a, b] = ImageIdsFromPairId(PairIdFromImageIds(90000, 12));
  EXPECT_EQ(a, 12u);
  EXPECT_EQ(b, 90000u);
  EXPECT_LT(PairIdFromImageIds(1, 900), PairIdFromImageIds(2, 3));
}

TEST(WorkspaceDatabase, EveryTableRoundTripsThroughAReopen) {
  TempDir dir;
  const std::string ws = dir.Sub("ws");
  const ImageFeatures f1 = RandomFeatures(500, 1);
  const ImageFeatures f2 = RandomFeatures(0, 2);  // an image with none
  const WorkspaceCamera camera = MakeCamera(1);
  const TwoViewGeometry geometry = MakeGeometry();
  const std::vector<FeatureMatch> matches = {{0, 1}, {5, 3}, {9, 9}, {4, 7}};
  ImageId id1 = 0, id2 = 0;
  {
    WorkspaceDatabase db(ws, WorkspaceDatabase::OpenMode::kCreate);
    EXPECT_TRUE(fs::exists(ws + "/database.db"));
    id1 = db.AddImage(&camera, MakeImage("a.jpg", 1), f1);
    id2 = db.AddImage(nullptr, MakeImage("b.jpg", 1), f2);
    db.RecordFailedImage({"bad.jpg", "truncated JPEG", 123, 456789});
    db.WritePairResults({{PairIdFromImageIds(id1, id2), matches, geometry}});
    db.WriteMeta("image_dir", "/photos");
  }
  WorkspaceDatabase db(ws, WorkspaceDatabase::OpenMode::kExisting);
  EXPECT_EQ(id1, 1u);
  EXPECT_EQ(id2, 2u);
  EXPECT_EQ(db.ReadMeta("schema_version"),
            std::to_string(WorkspaceDatabase::kSchemaVersion));
  EXPECT_TRUE(db.ReadMeta("vantage_version").has_value());
  EXPECT_EQ(db.ReadMeta("image_dir"), "/photos");
  EXPECT_FALSE(db.ReadMeta("no such key").has_value());

  const std::vector<WorkspaceCamera> cameras = db.ReadCameras();
  ASSERT_EQ(cameras.size(), 1u);
  EXPECT_EQ(cameras[0].camera.camera_id, 1u);
  EXPECT_EQ(cameras[0].camera.model, CameraModelId::kSimpleRadial);
  EXPECT_EQ(cameras[0].camera.width, 3072);
  EXPECT_EQ(cameras[0].camera.height, 2048);
  EXPECT_EQ(cameras[0].camera.params, camera.camera.params);
  EXPECT_TRUE(cameras[0].prior_focal_length);
  EXPECT_EQ(cameras[0].grouping_key, camera.grouping_key);

  const std::vector<WorkspaceImage> images = db.ReadImages();
  ASSERT_EQ(images.size(), 2u);
  EXPECT_EQ(images[0].name, "a.jpg");
  EXPECT_EQ(images[0].camera_id, 1u);
  EXPECT_EQ(images[0].width, 3072);
  EXPECT_EQ(images[0].height, 2048);
  EXPECT_EQ(images[0].exif_json, MakeImage("", 0).exif_json);
  EXPECT_EQ(images[0].num_keypoints, 500);
  EXPECT_EQ(images[1].num_keypoints, 0);
  EXPECT_GT(images[0].extracted_at, 1.6e9);  // a unix time, not zero
  EXPECT_LE(images[0].extracted_at, images[1].extracted_at);

  ExpectSameFeatures(db.ReadKeypoints(id1), db.ReadDescriptors(id1), f1);
  ExpectSameFeatures(db.ReadKeypoints(id2), db.ReadDescriptors(id2), f2);

  const std::vector<FailedImage> failed = db.ReadFailedImages();
  ASSERT_EQ(failed.size(), 1u);
  EXPECT_EQ(failed[0].name, "bad.jpg");
  EXPECT_EQ(failed[0].reason, "truncated JPEG");
  EXPECT_EQ(failed[0].file_size, 123);
  EXPECT_EQ(failed[0].file_mtime_ns, 456789);

  const PairId pair = PairIdFromImageIds(id1, id2);
  EXPECT_EQ(db.ReadMatches(pair), matches);
  EXPECT_EQ(db.ReadTriedPairIds(), std::set<PairId>{pair});
  const std::optional<TwoViewGeometry> g = db.ReadTwoViewGeometry(pair);
  ASSERT_TRUE(g.has_value());
  EXPECT_EQ(g->type, geometry.type);
  EXPECT_EQ(g->inlier_matches, geometry.inlier_matches);
  EXPECT_EQ(g->E, geometry.E);
  EXPECT_EQ(g->F, geometry.F);
  EXPECT_EQ(g->H, geometry.H);
  EXPECT_EQ(g->R, geometry.R);
  EXPECT_EQ(g->t, geometry.t);
  EXPECT_TRUE(g->has_relative_pose);
  EXPECT_EQ(g->num_inliers_E, 3);
  EXPECT_EQ(g->num_inliers_F, 4);
  EXPECT_EQ(g->num_inliers_H, 1);
  EXPECT_EQ(g->triangulation_angle_deg, 4.25);
  const std::vector<PairSummary> summaries = db.ReadPairSummaries();
  ASSERT_EQ(summaries.size(), 1u);
  EXPECT_EQ(summaries[0].num_matches, 4);
  EXPECT_EQ(summaries[0].num_inliers, 3);
  EXPECT_FALSE(db.ReadTwoViewGeometry(pair + 1).has_value());
}

TEST(WorkspaceDatabase, AddingAnImageIsOneTransaction) {
  TempDir dir;
  WorkspaceDatabase db(dir.Sub("ws"), WorkspaceDatabase::OpenMode::kCreate);
  const WorkspaceCamera camera1 = MakeCamera(1);
  db.AddImage(&camera1, MakeImage("a.jpg", 1), RandomFeatures(10, 1));
  db.RecordFailedImage({"b.jpg", "corrupt", 1, 2});
  // A second "a.jpg" violates the unique name after its camera row was
  // inserted: the whole image, camera included, must be rolled back.
  const WorkspaceCamera camera2 = MakeCamera(2);
  EXPECT_THROW(
      db.AddImage(&camera2, MakeImage("a.jpg", 2), RandomFeatures(10, 2)),
      InputError);
  EXPECT_EQ(db.ReadCameras().size(), 1u);
  EXPECT_EQ(db.ReadImages().size(), 1u);
  // A later success forgets the earlier failure of the same name.
  db.AddImage(nullptr, MakeImage("b.jpg", 1), RandomFeatures(3, 3));
  EXPECT_TRUE(db.ReadFailedImages().empty());
}

TEST(WorkspaceDatabase, ChangedExtractionOptionsAreRefusedByName) {
  TempDir dir;
  const std::string ws = dir.Sub("ws");
  {
    WorkspaceDatabase db(ws, WorkspaceDatabase::OpenMode::kCreate);
    db.CheckExtractionOptions({{"max_features", "8192"}, {"model", "A"}});
    db.AddImage(nullptr, MakeImage("a.jpg", 1), RandomFeatures(5, 1));
  }
  WorkspaceDatabase db(ws, WorkspaceDatabase::OpenMode::kCreate);
  db.CheckExtractionOptions({{"max_features", "8192"}, {"model", "A"}});
  try {
    db.CheckExtractionOptions({{"max_features", "4096"}, {"model", "A"}});
    FAIL() << "changed options were accepted";
  } catch (const InputError& e) {
    const std::string message = e.what();
    EXPECT_NE(message.find(ws), std::string::npos) << message;
    EXPECT_NE(message.find("max_features 8192 -> 4096"), std::string::npos)
        << message;
    EXPECT_EQ(message.find("model"), std::string::npos) << message;
    EXPECT_NE(message.find("--overwrite"), std::string::npos) << message;
  }
  EXPECT_EQ(db.ReadImages().size(), 1u);  // refusing deletes nothing
}

TEST(WorkspaceDatabase, OverwriteRebuildsFromScratch) {
  TempDir dir;
  const std::string ws = dir.Sub("ws");
  {
    WorkspaceDatabase db(ws, WorkspaceDatabase::OpenMode::kCreate);
    db.CheckExtractionOptions({{"max_features", "8192"}});
    db.AddImage(nullptr, MakeImage("a.jpg", 1), RandomFeatures(5, 1));
  }
  WorkspaceDatabase db(ws, WorkspaceDatabase::OpenMode::kCreate,
                       /*overwrite=*/true);
  EXPECT_TRUE(db.ReadImages().empty());
  db.CheckExtractionOptions({{"max_features", "4096"}});  // no conflict now
  EXPECT_EQ(db.ReadMeta("extraction_options"), R"({"max_features":"4096"})");
}

TEST(WorkspaceDatabase, ChangedMatchingOptionsClearOnlyTheMatches) {
  TempDir dir;
  WorkspaceDatabase db(dir.Sub("ws"), WorkspaceDatabase::OpenMode::kCreate);
  db.AddImage(nullptr, MakeImage("a.jpg", 1), RandomFeatures(5, 1));
  db.AddImage(nullptr, MakeImage("b.jpg", 1), RandomFeatures(5, 2));
  EXPECT_EQ(db.ResetMatchesIfOptionsChanged({{"ratio", "0.8"}}), "");
  db.WritePairResults({{PairIdFromImageIds(1, 2), {{0, 0}}, MakeGeometry()}});
  EXPECT_EQ(db.ResetMatchesIfOptionsChanged({{"ratio", "0.8"}}), "");
  EXPECT_EQ(db.ReadTriedPairIds().size(), 1u);
  EXPECT_EQ(db.ResetMatchesIfOptionsChanged({{"ratio", "0.7"}}),
            "ratio 0.8 -> 0.7");
  EXPECT_TRUE(db.ReadTriedPairIds().empty());
  EXPECT_TRUE(db.ReadMatches(PairIdFromImageIds(1, 2)).empty());
  EXPECT_EQ(db.ReadImages().size(), 2u);
  EXPECT_EQ(db.ResetMatchesIfOptionsChanged({{"ratio", "0.7"}}), "");
}

// The message must name the database file; the file must survive.
void ExpectRefused(const std::string& ws, bool overwrite,
                   const std::string& expected_reason) {
  const std::string path = ws + "/database.db";
  const auto size_before = fs::file_size(path);
  try {
    WorkspaceDatabase db(ws, WorkspaceDatabase::OpenMode::kCreate, overwrite);
    FAIL() << "opened " << path;
  } catch (const InputError& e) {
    const std::string message = e.what();
    EXPECT_EQ(message.rfind(path, 0), 0u) << message;
    EXPECT_NE(message.find(expected_reason), std::string::npos) << message;
    EXPECT_EQ(message.find('\n'), std::string::npos) << message;
  }
  EXPECT_EQ(fs::file_size(path), size_before);
}

TEST(WorkspaceDatabase, ForeignFilesAreRefusedEvenWithOverwrite) {
  TempDir dir;
  const std::string ws = dir.Sub("ws");
  fs::create_directories(ws);
  {
    std::ofstream(ws + "/database.db") << "these are my notes, not a database";
  }
  ExpectRefused(ws, false, "file is not a database");
  ExpectRefused(ws, true, "file is not a database");

  // Some other program's SQLite database (COLMAP's has no meta table).
  fs::remove(ws + "/database.db");
  RawExec(ws + "/database.db", "CREATE TABLE cameras (camera_id INTEGER);");
  ExpectRefused(ws, false, "not a Vantage workspace");
  ExpectRefused(ws, true, "not a Vantage workspace");
}

TEST(WorkspaceDatabase, CorruptDatabaseIsRefused) {
  TempDir dir;
  const std::string ws = dir.Sub("ws");
  {
    WorkspaceDatabase db(ws, WorkspaceDatabase::OpenMode::kCreate);
    db.AddImage(nullptr, MakeImage("a.jpg", 1), RandomFeatures(2000, 1));
  }
  const std::string path = ws + "/database.db";
  ASSERT_FALSE(fs::exists(path + "-wal") && fs::file_size(path + "-wal") > 0)
      << "closing should have checkpointed the WAL into the file";
  // Garbage over the first page after the 100-byte file header: the
  // schema table's b-tree page.
  {
    std::fstream f(path, std::ios::in | std::ios::out | std::ios::binary);
    f.seekp(100);
    const std::string garbage(400, '\x5a');
    f.write(garbage.data(), garbage.size());
  }
  ExpectRefused(ws, false, "malformed");
}

TEST(WorkspaceDatabase, OtherSchemaVersionIsRefusedUnlessOverwritten) {
  TempDir dir;
  const std::string ws = dir.Sub("ws");
  { WorkspaceDatabase db(ws, WorkspaceDatabase::OpenMode::kCreate); }
  RawExec(ws + "/database.db",
          "UPDATE meta SET value = '99' WHERE key = 'schema_version'");
  ExpectRefused(ws, false, "schema version 99");
  WorkspaceDatabase db(ws, WorkspaceDatabase::OpenMode::kCreate, true);
  EXPECT_EQ(db.ReadMeta("schema_version"),
            std::to_string(WorkspaceDatabase::kSchemaVersion));
}

TEST(WorkspaceDatabase, ExistingModeNeedsAWorkspace) {
  TempDir dir;
  try {
    WorkspaceDatabase db(dir.Sub("none"),
                         WorkspaceDatabase::OpenMode::kExisting);
    FAIL();
  } catch (const InputError& e) {
    EXPECT_NE(std::string(e.what()).find("vantage features"), std::string::npos)
        << e.what();
  }
  EXPECT_FALSE(fs::exists(dir.Sub("none")));  // nothing created on refusal
}

TEST(WorkspaceDatabase, InconsistentBlobIsReportedNotMisread) {
  TempDir dir;
  const std::string ws = dir.Sub("ws");
  {
    WorkspaceDatabase db(ws, WorkspaceDatabase::OpenMode::kCreate);
    db.AddImage(nullptr, MakeImage("a.jpg", 1), RandomFeatures(10, 1));
  }
  RawExec(ws + "/database.db", "UPDATE keypoints SET rows = 11");
  WorkspaceDatabase db(ws, WorkspaceDatabase::OpenMode::kExisting);
  EXPECT_THROW(db.ReadKeypoints(1), InputError);
  EXPECT_EQ(db.ReadDescriptors(1).rows(), 10);
}

TEST(WorkspaceReport, SectionsAreReplacedIndependently) {
  TempDir dir;
  UpdateWorkspaceReport(dir.path(), "features", {{"images", 11}});
  UpdateWorkspaceReport(dir.path(), "match", {{"pairs", 55}});
  UpdateWorkspaceReport(dir.path(), "features", {{"images", 12}});
  const nlohmann::json report = ReadWorkspaceReport(dir.path());
  EXPECT_EQ(report["features"]["images"], 12);
  EXPECT_EQ(report["match"]["pairs"], 55);
  EXPECT_FALSE(fs::exists(dir.Sub("report.json.tmp")));
  std::ofstream(dir.Sub("report.json")) << "{ not json";
  EXPECT_TRUE(ReadWorkspaceReport(dir.path()).empty());
}

}  // namespace
}  // namespace vantage
