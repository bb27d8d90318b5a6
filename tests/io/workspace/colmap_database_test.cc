// COLMAP 3.8's database.db: what the writer puts in each table (read back
// with SQLite's C API as COLMAP would), the reader on our file and on
// hloc's variant, and every schema the reader refuses.
#include "io/workspace/colmap_database.h"

#include <gtest/gtest.h>
#include <sqlite3.h>

#include <Eigen/Geometry>

#include <cmath>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <string>

#include "io/workspace/workspace_database.h"
#include "pipeline/base/error.h"
#include "tests/support/temp_dir.h"

namespace vantage {
namespace {

namespace fs = std::filesystem;
using TempDir = testing::ScopedTempDir;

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

// One integer from a query, through the C API.
int64_t RawInt(const std::string& path, const std::string& sql) {
  sqlite3* db = nullptr;
  EXPECT_EQ(sqlite3_open(path.c_str(), &db), SQLITE_OK);
  sqlite3_stmt* stmt = nullptr;
  EXPECT_EQ(sqlite3_prepare_v2(db, sql.c_str(), -1, &stmt, nullptr), SQLITE_OK)
      << sql;
  int64_t value = -1;
  if (sqlite3_step(stmt) == SQLITE_ROW) value = sqlite3_column_int64(stmt, 0);
  sqlite3_finalize(stmt);
  sqlite3_close(db);
  return value;
}

std::vector<Keypoint> Keypoints(int n) {
  std::vector<Keypoint> k(n);
  for (int i = 0; i < n; ++i) {
    k[i].x = 10.5f + i;
    k[i].y = 20.25f + 2 * i;
    k[i].scale = 1.5f + 0.1f * i;
    k[i].orientation = 0.3f * i;  // up to 0.3 * 19 < 2 pi
  }
  return k;
}

// A small valid database: two SIMPLE_RADIAL images of one camera, 20
// keypoints each, one verified pair with a pose.
std::string WriteSmallDatabase(const fs::path& dir) {
  const std::string path = (dir / "database.db").string();
  ColmapDatabaseWriter out(path, false);
  Camera camera;
  camera.camera_id = 1;
  camera.model = CameraModelId::kSimpleRadial;
  camera.width = 640;
  camera.height = 480;
  camera.params = {500, 320, 240, 0.01};
  out.WriteCamera(camera, true);
  for (ImageId id : {1u, 2u}) {
    out.WriteImage({id, "img" + std::to_string(id) + ".jpg", 1});
    out.WriteKeypoints(id, Keypoints(20));
    Descriptors d(20, 128);
    d.setConstant(static_cast<uint8_t>(id));
    out.WriteDescriptors(id, d);
  }
  std::vector<FeatureMatch> matches;
  for (uint32_t i = 0; i < 20; ++i) matches.push_back({i, 19 - i});
  out.WriteMatches(PairIdFromImageIds(1, 2), matches);
  ColmapDbTwoViewGeometry g;
  g.image_id1 = 1;
  g.image_id2 = 2;
  g.config = 2;
  g.inlier_matches.assign(matches.begin(), matches.begin() + 16);
  g.E << 0, -1, 0, 1, 0, 0, 0, 0, 0;
  g.F = 2 * g.E;
  g.H = Eigen::Matrix3d::Identity();
  g.has_relative_pose = true;
  g.R = Eigen::AngleAxisd(0.1, Eigen::Vector3d::UnitY()).toRotationMatrix();
  g.t = Eigen::Vector3d(1, 0, 0);
  out.WriteTwoViewGeometry(g);
  out.Commit();
  return path;
}

// The InputError's message, or "" when `f` does not throw one.
template <typename F>
std::string InputErrorOf(F f) {
  try {
    f();
  } catch (const InputError& e) {
    return e.what();
  }
  return "";
}

TEST(ColmapDatabase, WritesColmapsTablesAndLayouts) {
  TempDir dir;
  const std::string path = WriteSmallDatabase(dir.path());
  EXPECT_EQ(RawInt(path, "PRAGMA user_version"), 3800);
  EXPECT_EQ(RawInt(path, "SELECT model FROM cameras"), 2);  // SIMPLE_RADIAL
  EXPECT_EQ(RawInt(path, "SELECT prior_focal_length FROM cameras"), 1);
  EXPECT_EQ(RawInt(path, "SELECT cols FROM keypoints WHERE image_id = 1"), 6);
  EXPECT_EQ(RawInt(path,
                   "SELECT length(data) FROM keypoints WHERE "
                   "image_id = 1"),
            20 * 6 * 4);
  EXPECT_EQ(RawInt(path, "SELECT cols FROM descriptors WHERE image_id = 2"),
            128);
  // COLMAP's pair id of images 1 and 2.
  EXPECT_EQ(RawInt(path, "SELECT pair_id FROM two_view_geometries"),
            2147483647LL + 2);
  EXPECT_EQ(RawInt(path, "SELECT rows FROM two_view_geometries"), 16);
  EXPECT_EQ(RawInt(path, "SELECT length(E) FROM two_view_geometries"), 72);
  EXPECT_EQ(RawInt(path, "SELECT length(qvec) FROM two_view_geometries"), 32);
  EXPECT_FALSE(fs::exists(path + ".partial-" + std::to_string(getpid())));
}

TEST(ColmapDatabase, ReadsBackWhatItWrote) {
  TempDir dir;
  const std::string path = WriteSmallDatabase(dir.path());
  ColmapDatabaseReader in(path);
  const std::vector<ColmapDbCamera> cameras = in.ReadCameras();
  ASSERT_EQ(cameras.size(), 1u);
  EXPECT_EQ(cameras[0].camera.model, CameraModelId::kSimpleRadial);
  EXPECT_EQ(cameras[0].camera.params,
            (std::vector<double>{500, 320, 240, 0.01}));
  EXPECT_TRUE(cameras[0].prior_focal_length);
  const std::vector<ColmapDbImage> images = in.ReadImages();
  ASSERT_EQ(images.size(), 2u);
  EXPECT_EQ(images[1].name, "img2.jpg");
  const std::vector<Keypoint> written = Keypoints(20);
  const std::vector<Keypoint> read = in.ReadKeypoints(2);
  ASSERT_EQ(read.size(), 20u);
  for (size_t i = 0; i < read.size(); ++i) {
    EXPECT_EQ(read[i].x, written[i].x);
    EXPECT_EQ(read[i].y, written[i].y);
    // Through the affine shape and back: float rounding only.
    EXPECT_NEAR(read[i].scale, written[i].scale, 1e-5);
    EXPECT_NEAR(read[i].orientation, written[i].orientation, 1e-5);
  }
  const std::optional<Descriptors> d = in.ReadDescriptors(2);
  ASSERT_TRUE(d.has_value());
  EXPECT_EQ(d->rows(), 20);
  EXPECT_EQ((*d)(3, 7), 2);
  EXPECT_EQ(in.ReadMatches(PairIdFromImageIds(1, 2)).size(), 20u);
  int rows = 0;
  in.ForEachTwoViewGeometry([&](const ColmapDbTwoViewGeometry& g) {
    ++rows;
    EXPECT_EQ(g.image_id1, 1u);
    EXPECT_EQ(g.image_id2, 2u);
    EXPECT_EQ(g.config, 2);
    EXPECT_EQ(g.inlier_matches.size(), 16u);
    EXPECT_EQ(g.inlier_matches[3], (FeatureMatch{3, 16}));
    EXPECT_EQ(g.F(0, 1), -2);
    EXPECT_TRUE(g.has_relative_pose);
    EXPECT_LT(
        (g.R -
         Eigen::AngleAxisd(0.1, Eigen::Vector3d::UnitY()).toRotationMatrix())
            .norm(),
        1e-12);
  });
  EXPECT_EQ(rows, 1);
}

// hloc's database.py: keypoints of two columns, no descriptors, a
// SIMPLE_PINHOLE camera, and an identity qvec with a zero tvec for "no
// pose"; user_version left 0.
TEST(ColmapDatabase, ReadsHlocsVariant) {
  TempDir dir;
  const std::string path = WriteSmallDatabase(dir.path());
  RawExec(path,
          "PRAGMA user_version = 0; DELETE FROM descriptors; "
          "UPDATE keypoints SET rows = 2, cols = 2, data = "
          "x'0000C03F000020400000604000009040' WHERE image_id = 1;"
          "UPDATE cameras SET model = 0, params = "
          "x'0000000000407F4000000000000074400000000000006E40';"
          "UPDATE two_view_geometries SET qvec = "
          "x'000000000000F03F000000000000000000000000000000000000000000000000',"
          " tvec = zeroblob(24);");
  ColmapDatabaseReader in(path);
  EXPECT_EQ(in.user_version(), 0);
  const ColmapDbCamera c = in.ReadCameras().at(0);
  EXPECT_EQ(c.camera.model, CameraModelId::kPinhole);
  EXPECT_EQ(c.camera.params, (std::vector<double>{500, 500, 320, 240}));
  EXPECT_FALSE(in.ReadDescriptors(1).has_value());
  const std::vector<Keypoint> k = in.ReadKeypoints(1);
  ASSERT_EQ(k.size(), 2u);
  EXPECT_EQ(k[1].x, 3.5f);
  EXPECT_EQ(k[1].y, 4.5f);
  EXPECT_EQ(k[1].scale, 0.0f);
  in.ForEachTwoViewGeometry([](const ColmapDbTwoViewGeometry& g) {
    EXPECT_FALSE(g.has_relative_pose);
    EXPECT_EQ(g.inlier_matches.size(), 16u);
  });
}

// A plane seen by two pinhole cameras: the pixel homography converted to
// normalised coordinates maps normalised points as the pixel one maps
// pixels, and back.
TEST(ColmapDatabase, HomographyConversionsAgreeWithTheIntrinsics) {
  Camera c1, c2;
  c1.model = CameraModelId::kPinhole;
  c1.params = {800, 820, 320, 240};
  c2.model = CameraModelId::kSimpleRadial;
  c2.params = {600, 300, 200, 0};
  Eigen::Matrix3d h_pixels;
  h_pixels << 1.1, 0.02, 15, -0.01, 0.95, -7, 1e-5, 2e-5, 1;
  const Eigen::Matrix3d h_normalized = HomographyToNormalized(h_pixels, c1, c2);
  const Eigen::Vector3d x1_px(100, 50, 1);
  const Eigen::Vector3d x1_n((100 - 320) / 800.0, (50 - 240) / 820.0, 1);
  const Eigen::Vector3d x2_px = h_pixels * x1_px;
  const Eigen::Vector3d x2_n = h_normalized * x1_n;
  EXPECT_NEAR(x2_n.x() / x2_n.z(), (x2_px.x() / x2_px.z() - 300) / 600, 1e-12);
  EXPECT_NEAR(x2_n.y() / x2_n.z(), (x2_px.y() / x2_px.z() - 200) / 600, 1e-12);
  EXPECT_LT((HomographyToPixels(h_normalized, c1, c2) - h_pixels).norm(), 1e-9);
}

TEST(ColmapDatabase, RefusesOtherSchemasNamingTheFile) {
  struct Case {
    const char* what;
    const char* sql;
    const char* expected;
  };
  const Case cases[] = {
      {"no two_view_geometries", "DROP TABLE two_view_geometries",
       "no table two_view_geometries"},
      {"before two_view_geometries",
       "ALTER TABLE two_view_geometries RENAME TO inlier_matches",
       "older schema (inlier_matches"},
      {"a column renamed",
       "ALTER TABLE two_view_geometries RENAME COLUMN config TO configuration",
       "table two_view_geometries has no column config"},
      {"a later COLMAP",
       "CREATE TABLE rigs (rig_id INTEGER); CREATE TABLE frames (frame_id "
       "INTEGER)",
       "later schema (tables rigs and frames"},
      {"a Vantage workspace",
       "CREATE TABLE meta (key TEXT); CREATE TABLE failed_images (name TEXT)",
       "a Vantage workspace database"},
  };
  for (const Case& c : cases) {
    SCOPED_TRACE(c.what);
    TempDir dir;
    const std::string path = WriteSmallDatabase(dir.path());
    RawExec(path, c.sql);
    const std::string error =
        InputErrorOf([&] { ColmapDatabaseReader in(path); });
    EXPECT_NE(error.find(path + ": "), std::string::npos) << error;
    EXPECT_NE(error.find(c.expected), std::string::npos) << error;
    EXPECT_EQ(error.find('\n'), std::string::npos) << error;
  }
}

TEST(ColmapDatabase, RefusesFilesThatAreNoDatabase) {
  TempDir dir;
  const std::string text = (dir.path() / "notes.db").string();
  std::ofstream(text) << "this is not an SQLite file, it is long enough to "
                         "have a header of a hundred bytes. "
                      << std::string(200, 'x');
  EXPECT_NE(InputErrorOf([&] {
              ColmapDatabaseReader in(text);
            }).find(text + ": not a COLMAP database"),
            std::string::npos);
  const std::string missing = (dir.path() / "missing.db").string();
  EXPECT_NE(InputErrorOf([&] {
              ColmapDatabaseReader in(missing);
            }).find(missing + ": no such file"),
            std::string::npos);
  EXPECT_FALSE(fs::exists(missing));
  // A database COLMAP is still writing: rows in its -wal file.
  const std::string busy = WriteSmallDatabase(dir.path());
  std::ofstream(busy + "-wal") << "pending";
  EXPECT_NE(InputErrorOf([&] {
              ColmapDatabaseReader in(busy);
            }).find(busy + ": has changes not yet written into it"),
            std::string::npos);
}

TEST(ColmapDatabase, RefusesCamerasAndBlobsItCannotRead) {
  TempDir dir;
  const std::string path = WriteSmallDatabase(dir.path());
  RawExec(path, "UPDATE cameras SET model = 4");  // OPENCV
  ColmapDatabaseReader in(path);
  EXPECT_NE(InputErrorOf([&] {
              in.ReadCameras();
            }).find("camera 1: model OPENCV is not one Vantage has"),
            std::string::npos);
  RawExec(path, "UPDATE keypoints SET rows = 21 WHERE image_id = 1");
  ColmapDatabaseReader again(path);
  EXPECT_NE(InputErrorOf([&] {
              again.ReadKeypoints(1);
            }).find("keypoints of 1: blob has 480 bytes for 21 x 6"),
            std::string::npos);
}

TEST(ColmapDatabase, WriterLeavesNothingWithoutCommitAndKeepsAnExistingFile) {
  TempDir dir;
  const std::string path = (dir.path() / "database.db").string();
  {
    ColmapDatabaseWriter out(path, false);
    Camera camera;
    camera.camera_id = 1;
    camera.model = CameraModelId::kPinhole;
    camera.width = 10;
    camera.height = 10;
    camera.params = {1, 1, 5, 5};
    out.WriteCamera(camera, false);
  }  // no Commit: an exception on the way
  EXPECT_TRUE(fs::is_empty(dir.path()));
  std::ofstream(path) << "someone's file";
  EXPECT_NE(InputErrorOf([&] {
              ColmapDatabaseWriter out(path, false);
            }).find(path + ": exists"),
            std::string::npos);
  std::ifstream in(path);
  std::string kept;
  std::getline(in, kept);
  EXPECT_EQ(kept, "someone's file");
  Camera bal;
  bal.camera_id = 1;
  bal.model = CameraModelId::kBal;
  bal.params = {1, 0, 0};
  ColmapDatabaseWriter out(path, true);
  EXPECT_NE(InputErrorOf([&] {
              out.WriteCamera(bal, false);
            }).find("BAL camera, which COLMAP does not have"),
            std::string::npos);
}

}  // namespace
}  // namespace vantage
