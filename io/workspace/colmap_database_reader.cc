// ColmapDatabaseReader: COLMAP 3.8's database.db read and its schema
// recognised (colmap_database.h says how and why).
#include <Eigen/Geometry>
#include <cmath>
#include <cstring>
#include <filesystem>
#include <map>
#include <set>
#include <tuple>

#include "io/workspace/colmap_database.h"
#include "io/workspace/sqlite_database.h"
#include "io/workspace/workspace_blobs.h"
#include "pipeline/base/error.h"

namespace vantage {
namespace {

namespace fs = std::filesystem;
using io_internal::BlobSource;

// What the reader needs of each table; a table or column missing means
// another schema (or no COLMAP database at all).
const std::map<std::string, std::vector<std::string>>& RequiredColumns() {
  static const std::map<std::string, std::vector<std::string>> required = {
      {"cameras",
       {"camera_id", "model", "width", "height", "params",
        "prior_focal_length"}},
      {"images", {"image_id", "name", "camera_id"}},
      {"keypoints", {"image_id", "rows", "cols", "data"}},
      {"two_view_geometries",
       {"pair_id", "rows", "cols", "data", "config", "F", "E", "H", "qvec",
        "tvec"}},
  };
  return required;
}

std::set<std::string> Tables(SqliteDatabase& db) {
  std::set<std::string> tables;
  SqliteStatement select =
      db.Prepare("SELECT name FROM sqlite_master WHERE type = 'table'");
  while (select.Step()) tables.insert(select.ColumnText(0));
  return tables;
}

std::set<std::string> Columns(SqliteDatabase& db, const std::string& table) {
  std::set<std::string> columns;
  // PRAGMA table_info takes no bound parameter; the names are ours.
  SqliteStatement select =
      db.Prepare(("PRAGMA table_info(" + table + ")").c_str());
  while (select.Step()) columns.insert(select.ColumnText(1));
  return columns;
}

std::string Join(const std::vector<std::string>& names) {
  std::string out;
  for (const std::string& n : names) out += (out.empty() ? "" : ", ") + n;
  return out;
}

void CheckBlob(std::string_view blob, int64_t rows, int64_t cols,
               size_t value_bytes, const std::string& path, const char* table,
               int64_t row_id) {
  // Bounded before multiplying: the counts are the file's, any size.
  const bool plausible = rows >= 0 && cols >= 0 && cols <= 4096 &&
                         rows <= static_cast<int64_t>(blob.size());
  if (!plausible ||
      blob.size() != static_cast<size_t>(rows * cols) * value_bytes) {
    throw InputError(path + ": " + table + " of " + std::to_string(row_id) +
                     ": blob has " + std::to_string(blob.size()) +
                     " bytes for " + std::to_string(rows) + " x " +
                     std::to_string(cols) + " values of " +
                     std::to_string(value_bytes) + " bytes (damaged database)");
  }
}

// uint32 idx1, idx2 rows (the workspace's layout too).
std::vector<FeatureMatch> DecodeMatchBlob(std::string_view blob, int64_t rows,
                                          const std::string& path,
                                          const char* table, int64_t id) {
  CheckBlob(blob, rows, 2, sizeof(uint32_t), path, table, id);
  return io_internal::DecodeMatches(blob, rows, BlobSource{path, table, id});
}

// A 3x3 or 3- / 4-vector float64 blob; zero when empty or NULL (COLMAP
// writes empty blobs for a pair without inliers).
template <int R, int C>
Eigen::Matrix<double, R, C> OptionalMatrix(std::string_view blob,
                                           const std::string& path,
                                           const char* table, int64_t id) {
  if (blob.empty()) return Eigen::Matrix<double, R, C>::Zero();
  return io_internal::DecodeMatrix<R, C>(blob, BlobSource{path, table, id});
}

// Our orientation is in [0, 2 pi) (features/extraction).
float WrapOrientation(double radians) {
  const double two_pi = 2 * M_PI;
  double wrapped = std::fmod(radians, two_pi);
  if (wrapped < 0) wrapped += two_pi;
  return static_cast<float>(wrapped >= two_pi ? 0 : wrapped);
}

// The COLMAP models we have, by COLMAP id, and how many parameters
// COLMAP stores for each.
struct ColmapModel {
  int id;
  const char* name;
  int num_params;
};
constexpr ColmapModel kColmapModels[] = {
    {0, "SIMPLE_PINHOLE", 3},
    {1, "PINHOLE", 4},
    {2, "SIMPLE_RADIAL", 4},
    {3, "RADIAL", 5},
    {4, "OPENCV", 8},
    {5, "OPENCV_FISHEYE", 8},
    {6, "FULL_OPENCV", 12},
    {7, "FOV", 5},
    {8, "SIMPLE_RADIAL_FISHEYE", 4},
    {9, "RADIAL_FISHEYE", 5},
    {10, "THIN_PRISM_FISHEYE", 12},
};

std::string ColmapModelName(int id) {
  for (const ColmapModel& m : kColmapModels) {
    if (m.id == id) return m.name;
  }
  return "unknown model " + std::to_string(id);
}

}  // namespace

ColmapDatabaseReader::ColmapDatabaseReader(const std::string& path)
    : path_(path) {
  std::error_code error;
  if (!fs::is_regular_file(path, error)) {
    throw InputError(path + ": no such file");
  }
  // COLMAP keeps its database in WAL mode: a non-empty -wal file holds
  // rows the main file does not have yet (COLMAP still running, or
  // killed), which an immutable reader would not see.
  const std::string wal = path + "-wal";
  if (fs::exists(wal, error) && fs::file_size(wal, error) > 0) {
    throw InputError(path + ": has changes not yet written into it (" + wal +
                     "): is COLMAP still running on it? Let it finish, or "
                     "open the database once with COLMAP");
  }
  // Nobody writes the file while we read it: immutable, so no journal or
  // lock file appears beside someone else's database.
  db_ = std::make_unique<SqliteDatabase>(path,
                                         SqliteDatabase::ReadOnlySnapshot{});
  try {
    CheckSchema();
  } catch (const SqliteError& e) {
    // The first query is where SQLite finds out the file is no database.
    throw InputError(
        path + ": not a COLMAP database (SQLite: " + e.sqlite_message() + ")");
  }
}

ColmapDatabaseReader::~ColmapDatabaseReader() = default;

void ColmapDatabaseReader::CheckSchema() {
  const std::set<std::string> tables = Tables(*db_);
  if (tables.count("meta") && tables.count("failed_images")) {
    throw InputError(path_ +
                     ": a Vantage workspace database, not a COLMAP one "
                     "(map it with `vantage map IMAGES -w FOLDER`)");
  }
  if (tables.count("rigs") || tables.count("frames")) {
    throw InputError(path_ +
                     ": a COLMAP database of a later schema (tables rigs "
                     "and frames, COLMAP 3.12 or newer); Vantage reads "
                     "COLMAP 3.8's");
  }
  if (tables.count("inlier_matches") && !tables.count("two_view_geometries")) {
    throw InputError(path_ +
                     ": a COLMAP database of an older schema (inlier_matches, "
                     "no two_view_geometries); open it once with COLMAP 3.8 "
                     "to upgrade it");
  }
  for (const auto& [table, columns] : RequiredColumns()) {
    if (!tables.count(table)) {
      throw InputError(path_ + ": not COLMAP 3.8's database schema: no table " +
                       table);
    }
    const std::set<std::string> have = Columns(*db_, table);
    std::vector<std::string> missing;
    for (const std::string& c : columns) {
      if (!have.count(c)) missing.push_back(c);
    }
    if (!missing.empty()) {
      throw InputError(path_ + ": not COLMAP 3.8's database schema: table " +
                       table + " has no column " + Join(missing));
    }
  }
  has_matches_ = tables.count("matches") > 0;
  has_descriptors_ = tables.count("descriptors") > 0;
  user_version_ = std::stoi(db_->QueryText("PRAGMA user_version"));
}

std::vector<ColmapDbCamera> ColmapDatabaseReader::ReadCameras() {
  SqliteStatement select = db_->Prepare(
      "SELECT camera_id, model, width, height, params, prior_focal_length "
      "FROM cameras ORDER BY camera_id");
  std::vector<ColmapDbCamera> cameras;
  while (select.Step()) {
    ColmapDbCamera c;
    const int64_t id = select.ColumnInt(0);
    const int model = static_cast<int>(select.ColumnInt(1));
    const std::string_view blob = select.ColumnBlob(4);
    const std::string where = path_ + ": camera " + std::to_string(id);
    if (id < 1 || id > 2147483647) {
      throw InputError(where + ": camera id out of range");
    }
    std::vector<double> params(blob.size() / sizeof(double));
    if (blob.size() % sizeof(double) != 0) {
      throw InputError(where + ": params blob of " +
                       std::to_string(blob.size()) + " bytes (damaged)");
    }
    if (!blob.empty()) std::memcpy(params.data(), blob.data(), blob.size());
    const std::optional<CameraModelId> ours = ModelFromColmapId(model);
    if (!ours) {
      throw InputError(where + ": model " + ColmapModelName(model) +
                       " is not one Vantage has (SIMPLE_PINHOLE, PINHOLE, "
                       "SIMPLE_RADIAL, RADIAL)");
    }
    c.camera.model = *ours;
    // SIMPLE_PINHOLE f, cx, cy: a PINHOLE with fx = fy.
    if (model == 0 && params.size() == 3) {
      params = {params[0], params[0], params[1], params[2]};
    }
    const int expected = ModelInfo(c.camera.model).num_params;
    if (static_cast<int>(params.size()) != expected) {
      throw InputError(where + ": " + std::to_string(params.size()) +
                       " parameters for model " + ColmapModelName(model));
    }
    c.camera.camera_id = static_cast<CameraId>(id);
    c.camera.width = static_cast<int>(select.ColumnInt(2));
    c.camera.height = static_cast<int>(select.ColumnInt(3));
    if (c.camera.width <= 0 || c.camera.height <= 0) {
      throw InputError(where + ": image size " +
                       std::to_string(c.camera.width) + " x " +
                       std::to_string(c.camera.height));
    }
    c.camera.params = params;
    c.prior_focal_length = select.ColumnInt(5) != 0;
    cameras.push_back(std::move(c));
  }
  return cameras;
}

std::vector<ColmapDbImage> ColmapDatabaseReader::ReadImages() {
  SqliteStatement select = db_->Prepare(
      "SELECT image_id, name, camera_id FROM images ORDER BY image_id");
  std::vector<ColmapDbImage> images;
  while (select.Step()) {
    ColmapDbImage image;
    const int64_t id = select.ColumnInt(0);
    if (id < 1 || id >= 2147483647) {
      throw InputError(path_ + ": image id " + std::to_string(id) +
                       " out of range");
    }
    image.image_id = static_cast<ImageId>(id);
    image.name = select.ColumnText(1);
    image.camera_id = static_cast<CameraId>(select.ColumnInt(2));
    if (image.name.empty()) {
      throw InputError(path_ + ": image " + std::to_string(id) +
                       " has no name");
    }
    images.push_back(std::move(image));
  }
  return images;
}

std::vector<Keypoint> ColmapDatabaseReader::ReadKeypoints(ImageId image_id) {
  SqliteStatement select =
      db_->Prepare("SELECT rows, cols, data FROM keypoints WHERE image_id = ?");
  select.BindInt(1, image_id);
  if (!select.Step()) return {};
  const int64_t rows = select.ColumnInt(0), cols = select.ColumnInt(1);
  const std::string_view blob = select.ColumnBlob(2);
  if (rows > 0 && cols != 2 && cols != 4 && cols != 6) {
    throw InputError(path_ + ": keypoints of image " +
                     std::to_string(image_id) + ": " + std::to_string(cols) +
                     " columns (COLMAP writes 2, 4 or 6)");
  }
  CheckBlob(blob, rows, cols, sizeof(float), path_, "keypoints", image_id);
  std::vector<Keypoint> keypoints(static_cast<size_t>(rows));
  std::vector<float> row(static_cast<size_t>(cols));
  for (int64_t i = 0; i < rows; ++i) {
    std::memcpy(row.data(), blob.data() + i * cols * sizeof(float),
                cols * sizeof(float));
    Keypoint& k = keypoints[static_cast<size_t>(i)];
    k.x = row[0];
    k.y = row[1];
    if (cols == 4) {
      k.scale = row[2];
      k.orientation = WrapOrientation(row[3]);
    } else if (cols == 6) {
      // COLMAP's FeatureKeypoint: the affine shape [a11 a12; a21 a22] maps
      // the unit circle onto the feature; its scale is the mean length of
      // the two columns, its orientation the angle of the first.
      const double a11 = row[2], a12 = row[3], a21 = row[4], a22 = row[5];
      k.scale = static_cast<float>(
          0.5 * (std::hypot(a11, a21) + std::hypot(a12, a22)));
      k.orientation = WrapOrientation(std::atan2(a21, a11));
    }
  }
  return keypoints;
}

std::optional<Descriptors> ColmapDatabaseReader::ReadDescriptors(
    ImageId image_id) {
  if (!has_descriptors_) return std::nullopt;
  SqliteStatement select = db_->Prepare(
      "SELECT rows, cols, data FROM descriptors WHERE image_id = ?");
  select.BindInt(1, image_id);
  if (!select.Step()) return std::nullopt;
  const int64_t rows = select.ColumnInt(0), cols = select.ColumnInt(1);
  if (cols != 128) return std::nullopt;
  const std::string_view blob = select.ColumnBlob(2);
  CheckBlob(blob, rows, cols, 1, path_, "descriptors", image_id);
  Descriptors descriptors(rows, 128);
  if (!blob.empty()) std::memcpy(descriptors.data(), blob.data(), blob.size());
  return descriptors;
}

std::vector<FeatureMatch> ColmapDatabaseReader::ReadMatches(PairId pair_id) {
  if (!has_matches_) return {};
  SqliteStatement select =
      db_->Prepare("SELECT rows, cols, data FROM matches WHERE pair_id = ?");
  select.BindInt(1, static_cast<int64_t>(pair_id));
  if (!select.Step()) return {};
  const int64_t rows = select.ColumnInt(0), cols = select.ColumnInt(1);
  if (rows == 0) return {};
  if (cols != 2) {
    throw InputError(path_ + ": matches of pair " + std::to_string(pair_id) +
                     ": " + std::to_string(cols) + " columns, not 2");
  }
  return DecodeMatchBlob(select.ColumnBlob(2), rows, path_, "matches",
                         static_cast<int64_t>(pair_id));
}

void ColmapDatabaseReader::ForEachTwoViewGeometry(
    const std::function<void(const ColmapDbTwoViewGeometry&)>& visit) {
  SqliteStatement select = db_->Prepare(
      "SELECT pair_id, rows, cols, data, config, F, E, H, qvec, tvec FROM "
      "two_view_geometries ORDER BY pair_id");
  while (select.Step()) {
    const int64_t id = select.ColumnInt(0);
    if (id < 0) {
      throw InputError(path_ + ": two_view_geometries: pair id " +
                       std::to_string(id) + " out of range");
    }
    const PairId pair_id = static_cast<PairId>(id);
    ColmapDbTwoViewGeometry g;
    std::tie(g.image_id1, g.image_id2) = ImageIdsFromPairId(pair_id);
    if (g.image_id1 >= g.image_id2) {
      throw InputError(path_ + ": two_view_geometries: pair id " +
                       std::to_string(pair_id) +
                       " does not name two images, the first one first "
                       "(damaged database)");
    }
    const int64_t rows = select.ColumnInt(1), cols = select.ColumnInt(2);
    if (rows > 0) {
      if (cols != 2) {
        throw InputError(path_ + ": two_view_geometries of pair " +
                         std::to_string(pair_id) + ": " + std::to_string(cols) +
                         " columns, not 2");
      }
      g.inlier_matches = DecodeMatchBlob(select.ColumnBlob(3), rows, path_,
                                         "two_view_geometries", id);
    }
    g.config = static_cast<int>(select.ColumnInt(4));
    const char* t = "two_view_geometries";
    g.F = OptionalMatrix<3, 3>(select.ColumnBlob(5), path_, t, id);
    g.E = OptionalMatrix<3, 3>(select.ColumnBlob(6), path_, t, id);
    g.H = OptionalMatrix<3, 3>(select.ColumnBlob(7), path_, t, id);
    const Eigen::Vector4d q =
        OptionalMatrix<4, 1>(select.ColumnBlob(8), path_, t, id);
    const Eigen::Vector3d tvec =
        OptionalMatrix<3, 1>(select.ColumnBlob(9), path_, t, id);
    // A pose is a unit quaternion and a baseline; hloc's placeholder (an
    // identity and a zero tvec) and empty blobs are none.
    if (std::abs(q.norm() - 1) < 1e-6 && tvec.norm() > 0 && tvec.allFinite()) {
      g.has_relative_pose = true;
      g.R = Eigen::Quaterniond(q[0], q[1], q[2], q[3])
                .normalized()
                .toRotationMatrix();
      g.t = tvec.normalized();
    }
    visit(g);
  }
}

}  // namespace vantage
