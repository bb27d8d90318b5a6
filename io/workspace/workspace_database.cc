// Opening, creating and versioning the workspace, and its stored options.
// The table reads and writes are in workspace_tables.cc.
#include "io/workspace/workspace_database.h"

#include <filesystem>
#include <nlohmann/json.hpp>

#include "io/workspace/sqlite_database.h"
#include "io/workspace/workspace_lock.h"
#include "pipeline/base/error.h"

namespace vantage {
namespace {

namespace fs = std::filesystem;

constexpr PairId kMaxImageId = 2147483647;  // COLMAP's kMaxNumImages

// Table definitions; see the header for what each holds.
constexpr const char* kSchema = R"sql(
CREATE TABLE meta (key TEXT PRIMARY KEY NOT NULL, value TEXT NOT NULL);
CREATE TABLE cameras (
  camera_id INTEGER PRIMARY KEY NOT NULL,
  model TEXT NOT NULL,
  width INTEGER NOT NULL,
  height INTEGER NOT NULL,
  params BLOB NOT NULL,
  prior_focal_length INTEGER NOT NULL,
  grouping_key TEXT NOT NULL);
CREATE TABLE images (
  image_id INTEGER PRIMARY KEY NOT NULL,
  name TEXT NOT NULL UNIQUE,
  camera_id INTEGER NOT NULL REFERENCES cameras(camera_id),
  width INTEGER NOT NULL,
  height INTEGER NOT NULL,
  exif TEXT NOT NULL,
  extracted_at REAL NOT NULL);
CREATE TABLE keypoints (
  image_id INTEGER PRIMARY KEY NOT NULL REFERENCES images(image_id),
  rows INTEGER NOT NULL,
  data BLOB NOT NULL);
CREATE TABLE descriptors (
  image_id INTEGER PRIMARY KEY NOT NULL REFERENCES images(image_id),
  rows INTEGER NOT NULL,
  data BLOB NOT NULL);
CREATE TABLE matches (
  pair_id INTEGER PRIMARY KEY NOT NULL,
  rows INTEGER NOT NULL,
  data BLOB NOT NULL);
CREATE TABLE two_view_geometries (
  pair_id INTEGER PRIMARY KEY NOT NULL,
  type INTEGER NOT NULL,
  rows INTEGER NOT NULL,
  data BLOB NOT NULL,
  E BLOB NOT NULL,
  F BLOB NOT NULL,
  H BLOB NOT NULL,
  R BLOB NOT NULL,
  t BLOB NOT NULL,
  has_relative_pose INTEGER NOT NULL,
  num_inliers_E INTEGER NOT NULL,
  num_inliers_F INTEGER NOT NULL,
  num_inliers_H INTEGER NOT NULL,
  triangulation_angle_deg REAL NOT NULL,
  rejection INTEGER NOT NULL DEFAULT 0,
  risks INTEGER NOT NULL DEFAULT 0,
  rotation_std_px REAL NOT NULL DEFAULT 0);
CREATE TABLE failed_images (
  name TEXT PRIMARY KEY NOT NULL,
  reason TEXT NOT NULL,
  file_size INTEGER NOT NULL,
  file_mtime_ns INTEGER NOT NULL);
)sql";

// Version 1 -> 2: why a pair was rejected and how risky a verified one is.
// The stored pairs were judged by older gates, so they are redone; the
// features stay.
constexpr const char* kMigrateFrom1 = R"sql(
ALTER TABLE two_view_geometries ADD COLUMN rejection INTEGER NOT NULL DEFAULT 0;
ALTER TABLE two_view_geometries ADD COLUMN risks INTEGER NOT NULL DEFAULT 0;
ALTER TABLE two_view_geometries ADD COLUMN rotation_std_px REAL NOT NULL DEFAULT 0;
DELETE FROM matches; DELETE FROM two_view_geometries;
DELETE FROM meta WHERE key = 'matching_options';
)sql";

// The focal-length check (pipeline/stages/focal_check_stage.h) was made from
// the pairs, so it goes with them.
constexpr const char* kClearMatches =
    "DELETE FROM matches; DELETE FROM two_view_geometries; DELETE FROM meta "
    "WHERE key = 'focal_calibration';";

// The stored schema version; nullopt for a database without any table
// (new, or a zero-byte file). Throws InputError when the file is not a
// SQLite database, is corrupt, or is some other program's database.
std::optional<int> ReadSchemaVersion(SqliteDatabase& db) {
  try {
    SqliteStatement count = db.Prepare("SELECT count(*) FROM sqlite_master");
    count.Step();
    if (count.ColumnInt(0) == 0) return std::nullopt;
    SqliteStatement has_meta = db.Prepare(
        "SELECT count(*) FROM sqlite_master WHERE type = 'table' AND "
        "name = 'meta'");
    has_meta.Step();
    if (has_meta.ColumnInt(0) == 0) {
      throw InputError(db.path() +
                       ": not a Vantage workspace (a SQLite database "
                       "without Vantage's meta table)");
    }
    const std::string version =
        db.QueryText("SELECT value FROM meta WHERE key = 'schema_version'");
    try {
      return std::stoi(version);
    } catch (const std::logic_error&) {
      throw InputError(db.path() +
                       ": not a Vantage workspace (no valid "
                       "schema_version in its meta table)");
    }
  } catch (const SqliteError& e) {
    if (e.busy()) throw;  // in use by another process, not foreign
    throw InputError(db.path() + ": not a readable Vantage workspace: " +
                     e.sqlite_message());
  }
}

OptionsFingerprint ParseFingerprint(const std::string& text,
                                    const std::string& path) {
  try {
    return nlohmann::json::parse(text).get<OptionsFingerprint>();
  } catch (const nlohmann::json::exception& e) {
    throw InputError(path +
                     ": stored options are not a JSON object of "
                     "strings (corrupt workspace)");
  }
}

// "a 1 -> 2, b (unset) -> x"; empty when the two agree.
std::string DescribeDifferences(const OptionsFingerprint& stored,
                                const OptionsFingerprint& requested) {
  std::set<std::string> keys;
  for (const auto& [key, value] : stored) keys.insert(key);
  for (const auto& [key, value] : requested) keys.insert(key);
  std::string out;
  for (const std::string& key : keys) {
    const auto a = stored.find(key);
    const auto b = requested.find(key);
    const std::string before = a == stored.end() ? "(unset)" : a->second;
    const std::string after = b == requested.end() ? "(unset)" : b->second;
    if (before == after) continue;
    if (!out.empty()) out += ", ";
    out += key + " " + before + " -> " + after;
  }
  return out;
}

}  // namespace

PairId PairIdFromImageIds(ImageId a, ImageId b) {
  if (a > b) std::swap(a, b);
  return kMaxImageId * a + b;
}

std::pair<ImageId, ImageId> ImageIdsFromPairId(PairId pair_id) {
  return {static_cast<ImageId>(pair_id / kMaxImageId),
          static_cast<ImageId>(pair_id % kMaxImageId)};
}

WorkspaceDatabase::WorkspaceDatabase(const std::string& folder, OpenMode mode,
                                     bool overwrite)
    : folder_(folder), path_((fs::path(folder) / kFileName).string()) {
  std::error_code error;
  if (fs::exists(folder, error) && !fs::is_directory(folder, error)) {
    throw InputError(folder + ": the workspace is not a folder");
  }
  if (mode != OpenMode::kCreate && !fs::exists(path_, error)) {
    throw InputError(folder + ": no workspace here (no " + kFileName +
                     "); run `vantage features IMAGES_DIR -w " + folder +
                     "` first");
  }
  if (mode == OpenMode::kSnapshot) {
    OpenSnapshot();
    return;
  }
  if (!fs::create_directories(folder, error) && error) {
    throw IoError(folder +
                  ": cannot create the workspace folder: " + error.message());
  }
  // Before anything is read or deleted: a second process stops here.
  lock_ = WorkspaceLock::Acquire(folder);
  if (overwrite && fs::exists(path_, error)) {
    {
      // Only a Vantage workspace is deleted (see the header).
      SqliteDatabase old(path_, /*create=*/false);
      ReadSchemaVersion(old);
    }
    for (const char* suffix : {"", "-wal", "-shm"}) {
      fs::remove(path_ + suffix, error);
      if (error) {
        throw IoError(path_ + suffix +
                      ": cannot delete it for --overwrite: " + error.message());
      }
    }
  }

  db_ = std::make_unique<SqliteDatabase>(path_, /*create=*/true);
  std::optional<int> version = ReadSchemaVersion(*db_);
  if (version && *version == 1) {
    SqliteTransaction transaction(db_.get());
    db_->Execute(kMigrateFrom1);
    WriteMeta("schema_version", std::to_string(kSchemaVersion));
    transaction.Commit();
    version = kSchemaVersion;
  }
  if (version && *version != kSchemaVersion) {
    throw InputError(path_ + ": workspace schema version " +
                     std::to_string(*version) + ", but this vantage uses " +
                     std::to_string(kSchemaVersion) +
                     "; rebuild it with `vantage features IMAGES_DIR -w " +
                     folder + " --overwrite`");
  }
  // WAL: readers (a test polling progress) never block the writer, and a
  // commit is one sequential append. NORMAL sync is safe against a killed
  // process, which is what resuming is for.
  db_->QueryText("PRAGMA journal_mode = WAL");
  db_->Execute("PRAGMA synchronous = NORMAL");
  if (!version) CreateSchema();
}

void WorkspaceDatabase::OpenSnapshot() {
  std::error_code error;
  const std::string wal = path_ + "-wal";
  if (fs::exists(wal, error) && fs::file_size(wal, error) > 0) {
    throw InputError(path_ + ": has changes not yet written into it (" + wal +
                     "): a writer is running or was killed; rerun it (or "
                     "`vantage merge`) to completion first");
  }
  db_ = std::make_unique<SqliteDatabase>(path_,
                                         SqliteDatabase::ReadOnlySnapshot{});
  const std::optional<int> version = ReadSchemaVersion(*db_);
  if (!version || *version != kSchemaVersion) {
    throw InputError(path_ + ": not a workspace of schema version " +
                     std::to_string(kSchemaVersion));
  }
}

WorkspaceDatabase::~WorkspaceDatabase() = default;

void WorkspaceDatabase::CreateSchema() {
  SqliteTransaction transaction(db_.get());
  db_->Execute(kSchema);
  WriteMeta("schema_version", std::to_string(kSchemaVersion));
  WriteMeta("vantage_version", VANTAGE_VERSION);
  transaction.Commit();
}

std::optional<std::string> WorkspaceDatabase::ReadMeta(const std::string& key) {
  SqliteStatement select = db_->Prepare("SELECT value FROM meta WHERE key = ?");
  select.BindText(1, key);
  if (!select.Step()) return std::nullopt;
  return select.ColumnText(0);
}

void WorkspaceDatabase::WriteMeta(const std::string& key,
                                  const std::string& value) {
  db_->Prepare("INSERT OR REPLACE INTO meta (key, value) VALUES (?, ?)")
      .BindText(1, key)
      .BindText(2, value)
      .Run();
}

void WorkspaceDatabase::CheckExtractionOptions(
    const OptionsFingerprint& options) {
  const std::optional<std::string> stored = ReadMeta("extraction_options");
  if (!stored) {
    WriteMeta("extraction_options", nlohmann::json(options).dump());
    return;
  }
  const std::string changes =
      DescribeDifferences(ParseFingerprint(*stored, path_), options);
  if (!changes.empty()) {
    throw InputError(folder_ +
                     ": the workspace was extracted with other "
                     "options (" +
                     changes +
                     "); use --overwrite to rebuild it from scratch, or "
                     "another workspace");
  }
}

std::string WorkspaceDatabase::ResetMatchesIfOptionsChanged(
    const OptionsFingerprint& options) {
  const std::optional<std::string> stored = ReadMeta("matching_options");
  const std::string changes =
      stored ? DescribeDifferences(ParseFingerprint(*stored, path_), options)
             : std::string();
  if (stored && changes.empty()) return "";
  SqliteTransaction transaction(db_.get());
  if (!changes.empty()) db_->Execute(kClearMatches);
  WriteMeta("matching_options", nlohmann::json(options).dump());
  transaction.Commit();
  return changes;
}

void WorkspaceDatabase::ClearMatches() {
  SqliteTransaction transaction(db_.get());
  db_->Execute(kClearMatches);
  transaction.Commit();
}

}  // namespace vantage
