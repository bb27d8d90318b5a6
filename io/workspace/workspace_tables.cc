// WorkspaceDatabase's table reads and writes (opening and versioning are in
// workspace_database.cc).
#include <chrono>
#include <cmath>
#include <limits>

#include "io/workspace/sqlite_database.h"
#include "io/workspace/workspace_blobs.h"
#include "io/workspace/workspace_database.h"
#include "pipeline/base/error.h"

namespace vantage {
namespace {

using io_internal::BlobSource;

double UnixSeconds() {
  return std::chrono::duration<double>(
             std::chrono::system_clock::now().time_since_epoch())
      .count();
}

TwoViewGeometryType GeometryType(int64_t value, const std::string& path,
                                 PairId pair_id) {
  if (value < 0 || value > static_cast<int>(TwoViewGeometryType::kPanoramic)) {
    throw InputError(path + ": two_view_geometries of " +
                     std::to_string(pair_id) + ": unknown type " +
                     std::to_string(value) + " (corrupt workspace)");
  }
  return static_cast<TwoViewGeometryType>(value);
}

PairRejection Rejection(int64_t value, const std::string& path,
                        PairId pair_id) {
  if (value < 0 || value > static_cast<int>(PairRejection::kChanceInliers)) {
    throw InputError(path + ": two_view_geometries of " +
                     std::to_string(pair_id) + ": unknown rejection " +
                     std::to_string(value) + " (corrupt workspace)");
  }
  return static_cast<PairRejection>(value);
}

// The pair ids a query of one column selects.
std::set<PairId> PairIds(SqliteStatement select) {
  std::set<PairId> ids;
  while (select.Step()) ids.insert(static_cast<PairId>(select.ColumnInt(0)));
  return ids;
}

}  // namespace

std::vector<WorkspaceCamera> WorkspaceDatabase::ReadCameras() {
  SqliteStatement select = db_->Prepare(
      "SELECT camera_id, model, width, height, params, prior_focal_length, "
      "grouping_key FROM cameras ORDER BY camera_id");
  std::vector<WorkspaceCamera> cameras;
  while (select.Step()) {
    WorkspaceCamera c;
    c.camera.camera_id = static_cast<CameraId>(select.ColumnInt(0));
    const std::string model = select.ColumnText(1);
    const std::optional<CameraModelId> id = ModelFromName(model);
    if (!id) {
      throw InputError(path_ + ": camera " +
                       std::to_string(c.camera.camera_id) +
                       " has unknown model '" + model + "'");
    }
    c.camera.model = *id;
    c.camera.width = static_cast<int>(select.ColumnInt(2));
    c.camera.height = static_cast<int>(select.ColumnInt(3));
    c.camera.params.resize(ModelInfo(*id).num_params);
    io_internal::DecodeDoubles(
        select.ColumnBlob(4), c.camera.params.size(), c.camera.params.data(),
        BlobSource{path_, "params of camera", c.camera.camera_id});
    c.prior_focal_length = select.ColumnInt(5) != 0;
    c.grouping_key = select.ColumnText(6);
    cameras.push_back(std::move(c));
  }
  return cameras;
}

std::vector<WorkspaceImage> WorkspaceDatabase::ReadImages() {
  SqliteStatement select = db_->Prepare(
      "SELECT i.image_id, i.name, i.camera_id, i.width, i.height, i.exif, "
      "i.extracted_at, COALESCE(k.rows, 0) FROM images i LEFT JOIN keypoints "
      "k USING (image_id) ORDER BY i.image_id");
  std::vector<WorkspaceImage> images;
  while (select.Step()) {
    WorkspaceImage image;
    image.image_id = static_cast<ImageId>(select.ColumnInt(0));
    image.name = select.ColumnText(1);
    image.camera_id = static_cast<CameraId>(select.ColumnInt(2));
    image.width = static_cast<int>(select.ColumnInt(3));
    image.height = static_cast<int>(select.ColumnInt(4));
    image.exif_json = select.ColumnText(5);
    image.extracted_at = select.ColumnDouble(6);
    image.num_keypoints = static_cast<int>(select.ColumnInt(7));
    images.push_back(std::move(image));
  }
  return images;
}

ImageId WorkspaceDatabase::AddImage(const WorkspaceCamera* new_camera,
                                    const WorkspaceImage& image,
                                    const ImageFeatures& features) {
  // No descriptors at all is allowed: features imported without them
  // (hloc's databases), which only the mapper, never the matcher, reads.
  if (features.descriptors.rows() != 0 &&
      features.descriptors.rows() !=
          static_cast<Eigen::Index>(features.keypoints.size())) {
    throw std::logic_error("AddImage: keypoints and descriptors differ");
  }
  SqliteTransaction transaction(db_.get());
  if (new_camera != nullptr) {
    const Camera& c = new_camera->camera;
    db_->Prepare(
           "INSERT INTO cameras (camera_id, model, width, height, params, "
           "prior_focal_length, grouping_key) VALUES (?, ?, ?, ?, ?, ?, ?)")
        .BindInt(1, c.camera_id)
        .BindText(2, ModelInfo(c.model).name)
        .BindInt(3, c.width)
        .BindInt(4, c.height)
        .BindBlob(5,
                  io_internal::EncodeDoubles(c.params.data(), c.params.size()))
        .BindInt(6, new_camera->prior_focal_length ? 1 : 0)
        .BindText(7, new_camera->grouping_key)
        .Run();
  }
  SqliteStatement next =
      db_->Prepare("SELECT COALESCE(MAX(image_id), 0) + 1 FROM images");
  next.Step();
  const ImageId image_id = static_cast<ImageId>(next.ColumnInt(0));
  db_->Prepare(
         "INSERT INTO images (image_id, name, camera_id, width, height, exif, "
         "extracted_at) VALUES (?, ?, ?, ?, ?, ?, ?)")
      .BindInt(1, image_id)
      .BindText(2, image.name)
      .BindInt(3, image.camera_id)
      .BindInt(4, image.width)
      .BindInt(5, image.height)
      .BindText(6, image.exif_json)
      .BindDouble(7, UnixSeconds())
      .Run();
  const int64_t rows = static_cast<int64_t>(features.keypoints.size());
  db_->Prepare("INSERT INTO keypoints (image_id, rows, data) VALUES (?, ?, ?)")
      .BindInt(1, image_id)
      .BindInt(2, rows)
      .BindBlob(3, io_internal::EncodeKeypoints(features.keypoints))
      .Run();
  db_->Prepare(
         "INSERT INTO descriptors (image_id, rows, data) VALUES (?, ?, ?)")
      .BindInt(1, image_id)
      .BindInt(2, features.descriptors.rows())
      .BindBlob(3, io_internal::EncodeDescriptors(features.descriptors))
      .Run();
  db_->Prepare("DELETE FROM failed_images WHERE name = ?")
      .BindText(1, image.name)
      .Run();
  transaction.Commit();
  return image_id;
}

std::vector<Keypoint> WorkspaceDatabase::ReadKeypoints(ImageId image_id) {
  SqliteStatement select =
      db_->Prepare("SELECT rows, data FROM keypoints WHERE image_id = ?");
  select.BindInt(1, image_id);
  if (!select.Step()) {
    throw InputError(path_ + ": no keypoints for image " +
                     std::to_string(image_id));
  }
  return io_internal::DecodeKeypoints(select.ColumnBlob(1), select.ColumnInt(0),
                                      BlobSource{path_, "keypoints", image_id});
}

Descriptors WorkspaceDatabase::ReadDescriptors(ImageId image_id) {
  SqliteStatement select =
      db_->Prepare("SELECT rows, data FROM descriptors WHERE image_id = ?");
  select.BindInt(1, image_id);
  if (!select.Step()) {
    throw InputError(path_ + ": no descriptors for image " +
                     std::to_string(image_id));
  }
  return io_internal::DecodeDescriptors(
      select.ColumnBlob(1), select.ColumnInt(0),
      BlobSource{path_, "descriptors", image_id});
}

std::vector<FailedImage> WorkspaceDatabase::ReadFailedImages() {
  SqliteStatement select = db_->Prepare(
      "SELECT name, reason, file_size, file_mtime_ns FROM failed_images "
      "ORDER BY name");
  std::vector<FailedImage> failures;
  while (select.Step()) {
    failures.push_back({select.ColumnText(0), select.ColumnText(1),
                        select.ColumnInt(2), select.ColumnInt(3)});
  }
  return failures;
}

void WorkspaceDatabase::RecordFailedImage(const FailedImage& failure) {
  db_->Prepare(
         "INSERT OR REPLACE INTO failed_images (name, reason, file_size, "
         "file_mtime_ns) VALUES (?, ?, ?, ?)")
      .BindText(1, failure.name)
      .BindText(2, failure.reason)
      .BindInt(3, failure.file_size)
      .BindInt(4, failure.file_mtime_ns)
      .Run();
}

void WorkspaceDatabase::WritePairResults(
    const std::vector<PairResult>& results) {
  SqliteTransaction transaction(db_.get());
  SqliteStatement insert_matches = db_->Prepare(
      "INSERT OR REPLACE INTO matches (pair_id, rows, data) VALUES (?, ?, ?)");
  SqliteStatement insert_geometry = db_->Prepare(
      "INSERT OR REPLACE INTO two_view_geometries (pair_id, type, rows, data, "
      "E, F, H, R, t, has_relative_pose, num_inliers_E, num_inliers_F, "
      "num_inliers_H, triangulation_angle_deg, rejection, risks, "
      "rotation_std_px) VALUES (?, ?, ?, ?, ?, ?, ?, ?, ?, ?, ?, ?, ?, ?, ?, "
      "?, ?)");
  for (const PairResult& r : results) {
    const auto pair_id = static_cast<int64_t>(r.pair_id);
    insert_matches.BindInt(1, pair_id)
        .BindInt(2, static_cast<int64_t>(r.matches.size()))
        .BindBlob(3, io_internal::EncodeMatches(r.matches))
        .Run();
    const TwoViewGeometry& g = r.geometry;
    insert_geometry.BindInt(1, pair_id)
        .BindInt(2, static_cast<int>(g.type))
        .BindInt(3, static_cast<int64_t>(g.inlier_matches.size()))
        .BindBlob(4, io_internal::EncodeMatches(g.inlier_matches))
        .BindBlob(5, io_internal::EncodeMatrix(g.E))
        .BindBlob(6, io_internal::EncodeMatrix(g.F))
        .BindBlob(7, io_internal::EncodeMatrix(g.H))
        .BindBlob(8, io_internal::EncodeMatrix(g.R))
        .BindBlob(9, io_internal::EncodeMatrix(g.t))
        .BindInt(10, g.has_relative_pose ? 1 : 0)
        .BindInt(11, g.num_inliers_E)
        .BindInt(12, g.num_inliers_F)
        .BindInt(13, g.num_inliers_H)
        .BindDouble(14, g.triangulation_angle_deg)
        .BindInt(15, static_cast<int>(g.rejection))
        .BindInt(16, static_cast<int64_t>(g.risks))
        // SQLite has no infinity literal problem, but keep the column
        // finite: an undetermined pose is stored as -1.
        .BindDouble(17,
                    std::isfinite(g.rotation_std_px) ? g.rotation_std_px : -1.0)
        .Run();
  }
  transaction.Commit();
}

std::set<PairId> WorkspaceDatabase::ReadTriedPairIds() {
  return PairIds(db_->Prepare("SELECT pair_id FROM two_view_geometries"));
}

std::set<PairId> WorkspaceDatabase::ReadMatchedPairIds() {
  const std::string sql =
      "SELECT pair_id FROM two_view_geometries WHERE (risks & " +
      std::to_string(kRiskChained) + ") = 0";
  return PairIds(db_->Prepare(sql.c_str()));
}

std::vector<PairSummary> WorkspaceDatabase::ReadPairSummaries() {
  SqliteStatement select = db_->Prepare(
      "SELECT g.pair_id, g.type, COALESCE(m.rows, 0), g.rows, g.rejection, "
      "g.risks FROM "
      "two_view_geometries g LEFT JOIN matches m USING (pair_id) ORDER BY "
      "g.pair_id");
  std::vector<PairSummary> pairs;
  while (select.Step()) {
    PairSummary s;
    s.pair_id = static_cast<PairId>(select.ColumnInt(0));
    s.type = GeometryType(select.ColumnInt(1), path_, s.pair_id);
    s.num_matches = static_cast<int>(select.ColumnInt(2));
    s.num_inliers = static_cast<int>(select.ColumnInt(3));
    s.rejection = Rejection(select.ColumnInt(4), path_, s.pair_id);
    s.risks = static_cast<uint32_t>(select.ColumnInt(5));
    pairs.push_back(s);
  }
  return pairs;
}

std::vector<FeatureMatch> WorkspaceDatabase::ReadMatches(PairId pair_id) {
  SqliteStatement select =
      db_->Prepare("SELECT rows, data FROM matches WHERE pair_id = ?");
  select.BindInt(1, static_cast<int64_t>(pair_id));
  if (!select.Step()) return {};
  return io_internal::DecodeMatches(
      select.ColumnBlob(1), select.ColumnInt(0),
      BlobSource{path_, "matches", static_cast<int64_t>(pair_id)});
}

std::optional<TwoViewGeometry> WorkspaceDatabase::ReadTwoViewGeometry(
    PairId pair_id) {
  SqliteStatement select = db_->Prepare(
      "SELECT type, rows, data, E, F, H, R, t, has_relative_pose, "
      "num_inliers_E, num_inliers_F, num_inliers_H, triangulation_angle_deg, "
      "rejection, risks, rotation_std_px FROM two_view_geometries WHERE "
      "pair_id = ?");
  select.BindInt(1, static_cast<int64_t>(pair_id));
  if (!select.Step()) return std::nullopt;
  const BlobSource source{path_, "two_view_geometries",
                          static_cast<int64_t>(pair_id)};
  TwoViewGeometry g;
  g.type = GeometryType(select.ColumnInt(0), path_, pair_id);
  g.inlier_matches = io_internal::DecodeMatches(select.ColumnBlob(2),
                                                select.ColumnInt(1), source);
  g.E = io_internal::DecodeMatrix<3, 3>(select.ColumnBlob(3), source);
  g.F = io_internal::DecodeMatrix<3, 3>(select.ColumnBlob(4), source);
  g.H = io_internal::DecodeMatrix<3, 3>(select.ColumnBlob(5), source);
  g.R = io_internal::DecodeMatrix<3, 3>(select.ColumnBlob(6), source);
  g.t = io_internal::DecodeMatrix<3, 1>(select.ColumnBlob(7), source);
  g.has_relative_pose = select.ColumnInt(8) != 0;
  g.num_inliers_E = static_cast<int>(select.ColumnInt(9));
  g.num_inliers_F = static_cast<int>(select.ColumnInt(10));
  g.num_inliers_H = static_cast<int>(select.ColumnInt(11));
  g.triangulation_angle_deg = select.ColumnDouble(12);
  g.rejection = Rejection(select.ColumnInt(13), path_, pair_id);
  g.risks = static_cast<uint32_t>(select.ColumnInt(14));
  const double std_px = select.ColumnDouble(15);
  g.rotation_std_px =
      std_px < 0 ? std::numeric_limits<double>::infinity() : std_px;
  return g;
}

}  // namespace vantage
