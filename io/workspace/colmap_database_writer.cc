// ColmapDatabaseWriter: a new COLMAP 3.8 database.db, written whole under
// a temporary name and renamed.
#include <unistd.h>

#include <Eigen/Geometry>
#include <cmath>
#include <filesystem>

#include "io/workspace/colmap_database.h"
#include "io/workspace/sqlite_database.h"
#include "io/workspace/workspace_blobs.h"
#include "pipeline/base/error.h"

namespace vantage {
namespace {

namespace fs = std::filesystem;

// COLMAP 3.8's tables, as its Database::CreateTables makes them (the
// column types and constraints are COLMAP's, so that COLMAP's own
// checks, e.g. the image id range, hold for the file we write).
constexpr const char* kSchema = R"sql(
CREATE TABLE cameras
  (camera_id INTEGER PRIMARY KEY AUTOINCREMENT NOT NULL,
   model INTEGER NOT NULL, width INTEGER NOT NULL, height INTEGER NOT NULL,
   params BLOB, prior_focal_length INTEGER NOT NULL);
CREATE TABLE images
  (image_id INTEGER PRIMARY KEY AUTOINCREMENT NOT NULL,
   name TEXT NOT NULL UNIQUE, camera_id INTEGER NOT NULL,
   prior_qw REAL, prior_qx REAL, prior_qy REAL, prior_qz REAL,
   prior_tx REAL, prior_ty REAL, prior_tz REAL,
   CONSTRAINT image_id_check CHECK(image_id >= 0 and image_id < 2147483647),
   FOREIGN KEY(camera_id) REFERENCES cameras(camera_id));
CREATE UNIQUE INDEX index_name ON images(name);
CREATE TABLE keypoints
  (image_id INTEGER PRIMARY KEY NOT NULL, rows INTEGER NOT NULL,
   cols INTEGER NOT NULL, data BLOB,
   FOREIGN KEY(image_id) REFERENCES images(image_id) ON DELETE CASCADE);
CREATE TABLE descriptors
  (image_id INTEGER PRIMARY KEY NOT NULL, rows INTEGER NOT NULL,
   cols INTEGER NOT NULL, data BLOB,
   FOREIGN KEY(image_id) REFERENCES images(image_id) ON DELETE CASCADE);
CREATE TABLE matches
  (pair_id INTEGER PRIMARY KEY NOT NULL, rows INTEGER NOT NULL,
   cols INTEGER NOT NULL, data BLOB);
CREATE TABLE two_view_geometries
  (pair_id INTEGER PRIMARY KEY NOT NULL, rows INTEGER NOT NULL,
   cols INTEGER NOT NULL, data BLOB, config INTEGER NOT NULL,
   F BLOB, E BLOB, H BLOB, qvec BLOB, tvec BLOB);
PRAGMA user_version = 3800;
)sql";

}  // namespace

ColmapDatabaseWriter::ColmapDatabaseWriter(const std::string& path,
                                           bool overwrite)
    : path_(path), tmp_path_(path + ".partial-" + std::to_string(getpid())) {
  std::error_code error;
  if (fs::exists(path, error) && !overwrite) {
    throw InputError(path + ": exists (use --overwrite to replace it)");
  }
  if (fs::is_directory(path, error)) {
    throw InputError(path + ": is a folder, not a database file");
  }
  fs::remove(tmp_path_, error);  // a killed run's leftover of this pid
  db_ = std::make_unique<SqliteDatabase>(tmp_path_, true);
  // One transaction, no journal: the file is private until the rename.
  db_->Execute("PRAGMA journal_mode = OFF; PRAGMA synchronous = OFF;");
  db_->Execute(kSchema);
  db_->Execute("BEGIN");
}

ColmapDatabaseWriter::~ColmapDatabaseWriter() {
  if (committed_) return;
  db_.reset();
  std::error_code ignored;
  fs::remove(tmp_path_, ignored);
}

void ColmapDatabaseWriter::WriteCamera(const Camera& camera,
                                       bool prior_focal_length) {
  const std::optional<int> model = ColmapModelId(camera.model);
  if (!model) {
    throw InputError(path_ + ": camera " + std::to_string(camera.camera_id) +
                     " is a " + ModelInfo(camera.model).name +
                     " camera, which COLMAP does not have");
  }
  db_->Prepare(
         "INSERT INTO cameras (camera_id, model, width, height, params, "
         "prior_focal_length) VALUES (?, ?, ?, ?, ?, ?)")
      .BindInt(1, camera.camera_id)
      .BindInt(2, *model)
      .BindInt(3, camera.width)
      .BindInt(4, camera.height)
      .BindBlob(5, io_internal::EncodeDoubles(camera.params.data(),
                                              camera.params.size()))
      .BindInt(6, prior_focal_length ? 1 : 0)
      .Run();
}

void ColmapDatabaseWriter::WriteImage(const ColmapDbImage& image) {
  // The pose priors stay NULL: COLMAP writes its NaN "no prior" that way.
  db_->Prepare(
         "INSERT INTO images (image_id, name, camera_id) VALUES (?, ?, "
         "?)")
      .BindInt(1, image.image_id)
      .BindText(2, image.name)
      .BindInt(3, image.camera_id)
      .Run();
}

void ColmapDatabaseWriter::WriteKeypoints(
    ImageId image_id, const std::vector<Keypoint>& keypoints) {
  std::vector<float> values;
  values.reserve(keypoints.size() * 6);
  for (const Keypoint& k : keypoints) {
    // COLMAP's FeatureKeypoint(x, y, scale, orientation): a rotation by
    // the orientation scaled by the scale.
    const double c = std::cos(k.orientation), s = std::sin(k.orientation);
    const float a[6] = {k.x,
                        k.y,
                        static_cast<float>(k.scale * c),
                        static_cast<float>(-k.scale * s),
                        static_cast<float>(k.scale * s),
                        static_cast<float>(k.scale * c)};
    values.insert(values.end(), a, a + 6);
  }
  db_->Prepare(
         "INSERT INTO keypoints (image_id, rows, cols, data) VALUES (?, ?, "
         "6, ?)")
      .BindInt(1, image_id)
      .BindInt(2, static_cast<int64_t>(keypoints.size()))
      .BindBlob(3,
                std::string_view(reinterpret_cast<const char*>(values.data()),
                                 values.size() * sizeof(float)))
      .Run();
}

void ColmapDatabaseWriter::WriteDescriptors(ImageId image_id,
                                            const Descriptors& descriptors) {
  db_->Prepare(
         "INSERT INTO descriptors (image_id, rows, cols, data) VALUES (?, ?, "
         "128, ?)")
      .BindInt(1, image_id)
      .BindInt(2, descriptors.rows())
      .BindBlob(3, io_internal::EncodeDescriptors(descriptors))
      .Run();
}

void ColmapDatabaseWriter::WriteMatches(
    PairId pair_id, const std::vector<FeatureMatch>& matches) {
  db_->Prepare(
         "INSERT INTO matches (pair_id, rows, cols, data) VALUES (?, ?, 2, "
         "?)")
      .BindInt(1, static_cast<int64_t>(pair_id))
      .BindInt(2, static_cast<int64_t>(matches.size()))
      .BindBlob(3, io_internal::EncodeMatches(matches))
      .Run();
}

void ColmapDatabaseWriter::WriteTwoViewGeometry(
    const ColmapDbTwoViewGeometry& g) {
  const PairId pair_id = PairIdFromImageIds(g.image_id1, g.image_id2);
  SqliteStatement insert = db_->Prepare(
      "INSERT INTO two_view_geometries (pair_id, rows, cols, data, config, "
      "F, E, H, qvec, tvec) VALUES (?, ?, 2, ?, ?, ?, ?, ?, ?, ?)");
  insert.BindInt(1, static_cast<int64_t>(pair_id))
      .BindInt(2, static_cast<int64_t>(g.inlier_matches.size()))
      .BindBlob(3, io_internal::EncodeMatches(g.inlier_matches))
      .BindInt(4, g.config);
  if (g.inlier_matches.empty()) {
    // As COLMAP: no model, empty blobs.
    for (int i = 5; i <= 9; ++i) insert.BindBlob(i, std::string_view());
  } else {
    const Eigen::Quaterniond q(g.R);
    const Eigen::Vector4d qvec =
        g.has_relative_pose ? Eigen::Vector4d(q.w(), q.x(), q.y(), q.z())
                            : Eigen::Vector4d(1, 0, 0, 0);
    const Eigen::Vector3d tvec =
        g.has_relative_pose ? g.t : Eigen::Vector3d::Zero();
    insert.BindBlob(5, io_internal::EncodeMatrix<3, 3>(g.F))
        .BindBlob(6, io_internal::EncodeMatrix<3, 3>(g.E))
        .BindBlob(7, io_internal::EncodeMatrix<3, 3>(g.H))
        .BindBlob(8, io_internal::EncodeMatrix<4, 1>(qvec))
        .BindBlob(9, io_internal::EncodeMatrix<3, 1>(tvec));
  }
  insert.Run();
}

void ColmapDatabaseWriter::Commit() {
  db_->Execute("COMMIT");
  db_.reset();  // closed before it is renamed
  std::error_code error;
  fs::rename(tmp_path_, path_, error);
  if (error) {
    const std::string why = error.message();
    fs::remove(tmp_path_, error);
    throw IoError(path_ + ": cannot rename into place: " + why);
  }
  committed_ = true;
}

}  // namespace vantage
