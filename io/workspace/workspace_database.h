// The resumable workspace: a folder holding `database.db`, a SQLite file of
// cameras, images, keypoints, descriptors, matches and verified two-view
// geometries, so that `vantage features` / `vantage match` can be killed
// and re-run without redoing finished work.
//
// Tables (blob layouts in io/workspace/workspace_blobs.h):
//   meta                 key -> value: schema_version, vantage_version,
//                        extraction_options, matching_options (JSON
//                        objects of option name -> value), image_dir,
//                        imported_from (features and matches imported
//                        from a COLMAP database: the stages keep them)
//   cameras              camera_id, model, width, height, params (float64),
//                        prior_focal_length, grouping_key
//   images               image_id, name UNIQUE, camera_id, width, height,
//                        exif (JSON text), extracted_at (unix seconds)
//   keypoints            image_id, rows, data
//   descriptors          image_id, rows, data
//   matches              pair_id, rows, data (every pair tried)
//   two_view_geometries  pair_id, type, rows, data (inliers), E, F, H, R, t,
//                        has_relative_pose, num_inliers_E/F/H,
//                        triangulation_angle_deg (every pair tried)
//   failed_images        name, reason, file_size, file_mtime_ns
//   vocabulary           vocabulary_id, rows, cols, trained_on_images,
//                        options (JSON), data (float32): retrieval's
//                        visual words (created on first use)
//   global_descriptors   image_id, vocabulary_id, rows, data (float32)
//   selected_pairs       position, pair_id: the pairs a stored selection
//                        chose (`vantage match --select-only`), its id in
//                        meta's selection_id (created on first use)
// One image (row, keypoints, descriptors, a new camera) is one transaction,
// and so is each batch of pair results: a killed run loses at most the
// image or batch in flight. The journal is WAL with synchronous=NORMAL,
// which survives a killed process (not necessarily a power cut).
//
// Not thread-safe: one thread uses a WorkspaceDatabase at a time.
#pragma once

#include <map>
#include <memory>
#include <optional>
#include <set>
#include <string>
#include <vector>

#include "pipeline/model/feature_types.h"
#include "pipeline/model/types.h"

namespace vantage {

class SqliteDatabase;
class WorkspaceLock;

using PairId = uint64_t;

// COLMAP's pair id, id1 * 2147483647 + id2 with id1 < id2, so that (a, b)
// and (b, a) share one id and the pair order follows the first image.
PairId PairIdFromImageIds(ImageId a, ImageId b);
std::pair<ImageId, ImageId> ImageIdsFromPairId(PairId pair_id);

// Option name -> value as text. Stored per workspace so that a later run
// can say which option changed, not merely that something did.
using OptionsFingerprint = std::map<std::string, std::string>;

struct WorkspaceCamera {
  Camera camera;
  // The focal length is known (given intrinsics or EXIF), not a guess; two-
  // view verification uses the essential matrix only then.
  bool prior_focal_length = false;
  // What the images sharing this camera have in common (e.g. EXIF make,
  // model, focal length and image size), so a resumed run finds it again.
  std::string grouping_key;
};

struct WorkspaceImage {
  ImageId image_id = 0;  // assigned by AddImage
  std::string name;      // relative to the image folder
  CameraId camera_id = 0;
  int width = 0;
  int height = 0;
  std::string exif_json;    // the EXIF fields read, as a JSON object
  double extracted_at = 0;  // unix seconds of the commit, set by AddImage
  int num_keypoints = 0;    // filled by ReadImages
};

struct FailedImage {
  std::string name;
  std::string reason;
  // The file as it was when it failed: a resumed run retries it only if
  // it changed since (-1 / 0 when it could not be read).
  int64_t file_size = -1;
  int64_t file_mtime_ns = 0;
};

struct PairResult {
  PairId pair_id = 0;
  std::vector<FeatureMatch> matches;  // before verification
  TwoViewGeometry geometry;
};

// The stored row of one pair without its blobs, for summaries.
struct PairSummary {
  PairId pair_id = 0;
  TwoViewGeometryType type = TwoViewGeometryType::kUndefined;
  int num_matches = 0;
  int num_inliers = 0;
  PairRejection rejection = PairRejection::kNone;
  uint32_t risks = kRiskNone;  // PairRisk bits
};

// The visual vocabulary of retrieval (features/retrieval/visual_vocabulary.h),
// kept so that a resumed or grown folder reuses it.
struct StoredVocabulary {
  int64_t vocabulary_id = 0;  // assigned by WriteVocabulary
  int rows = 0;               // words
  int cols = 0;               // values per word
  int trained_on_images = 0;  // images in the workspace when trained
  std::string options;        // how it was trained (JSON text)
  std::vector<float> data;    // rows x cols, row-major
};

class WorkspaceDatabase {
 public:
  static constexpr int kSchemaVersion = 2;
  static constexpr const char* kFileName = "database.db";

  enum class OpenMode {
    kCreate,    // make the folder and the database if missing
    kExisting,  // the workspace must exist (`vantage match`)
    // Read-only, no lock, no journal (SqliteDatabase::ReadOnlySnapshot):
    // what shard jobs on other machines read while nobody writes it (the
    // features of `vantage match --shard`). Refused while the workspace
    // holds changes not yet folded into database.db (a -wal file left by
    // a killed writer), since an immutable reader would not see them.
    kSnapshot,
  };

  // Throws InputError naming the file when it is not a SQLite database, is
  // corrupt, is not a Vantage workspace, or has another schema version;
  // WorkspaceInUse when another process has it open
  // (io/workspace/workspace_lock.h); IoError when the system refuses (full
  // disk, read-only, permission). `overwrite` first deletes an existing Vantage
  // workspace database (of any version); a file that is not one is refused even
  // then, so that a mistyped -w cannot delete someone else's database.
  WorkspaceDatabase(const std::string& folder, OpenMode mode,
                    bool overwrite = false);
  ~WorkspaceDatabase();
  WorkspaceDatabase(const WorkspaceDatabase&) = delete;
  WorkspaceDatabase& operator=(const WorkspaceDatabase&) = delete;

  const std::string& folder() const { return folder_; }
  const std::string& path() const { return path_; }

  // Stores the options on first use; afterwards throws InputError naming
  // the workspace and every option that differs from the stored one.
  void CheckExtractionOptions(const OptionsFingerprint& options);
  // Stores the options; when they differ from the stored ones, deletes all
  // matches and geometries (they were made with other settings) and
  // returns what changed, e.g. "ratio 0.8 -> 0.7"; empty if nothing did.
  std::string ResetMatchesIfOptionsChanged(const OptionsFingerprint& options);

  std::optional<std::string> ReadMeta(const std::string& key);
  void WriteMeta(const std::string& key, const std::string& value);

  std::vector<WorkspaceCamera> ReadCameras();
  std::vector<WorkspaceImage> ReadImages();  // by image id
  // In one transaction: `new_camera` if not null, the image row (its id the
  // next free one, returned), keypoints and descriptors (one row per
  // keypoint, or none: imported features without descriptors); forgets an
  // earlier failure of the same name. Throws InputError if the name exists.
  ImageId AddImage(const WorkspaceCamera* new_camera,
                   const WorkspaceImage& image, const ImageFeatures& features);
  std::vector<Keypoint> ReadKeypoints(ImageId image_id);
  Descriptors ReadDescriptors(ImageId image_id);

  std::vector<FailedImage> ReadFailedImages();         // by name
  void RecordFailedImage(const FailedImage& failure);  // replaces by name

  // Writes every result's matches and geometry in one transaction.
  void WritePairResults(const std::vector<PairResult>& results);
  std::set<PairId> ReadTriedPairIds();  // pairs with a stored geometry
  // Of those, the ones not chained (kRiskChained: verified from shared
  // tracks alone, never matched): a selection that asks for a chained pair
  // matches it whole, and the result replaces the chained one.
  std::set<PairId> ReadMatchedPairIds();
  std::vector<PairSummary> ReadPairSummaries();  // by pair id
  std::vector<FeatureMatch> ReadMatches(PairId pair_id);
  std::optional<TwoViewGeometry> ReadTwoViewGeometry(PairId pair_id);
  void ClearMatches();  // matches and geometries of every pair

  // The pairs a selection chose to match, in order, with an id that names
  // that selection (io/workspace/workspace_selection_table.cc): what
  // `vantage match --shard I/N` jobs split. Writing replaces the list.
  void WriteSelectedPairs(const std::vector<PairId>& pairs,
                          const std::string& selection_id);
  // Empty (and an empty id) when nothing was stored.
  std::vector<PairId> ReadSelectedPairs(std::string* selection_id);

  // Retrieval (io/workspace/workspace_retrieval_tables.cc). The tables are
  // created on first use; features and matches do not depend on them.
  std::optional<StoredVocabulary> ReadVocabulary();
  // Replaces the vocabulary and deletes the global descriptors made with
  // the old one, in one transaction; returns the new id.
  int64_t WriteVocabulary(const StoredVocabulary& vocabulary);
  // Image id -> global descriptor, for images described with that
  // vocabulary.
  std::map<ImageId, std::vector<float>> ReadGlobalDescriptors(
      int64_t vocabulary_id);
  void WriteGlobalDescriptors(
      int64_t vocabulary_id,
      const std::vector<std::pair<ImageId, std::vector<float>>>& rows);

 private:
  void OpenSnapshot();
  void CreateSchema();
  void CreateRetrievalTables();
  void CheckSchema();

  std::string folder_;
  std::string path_;
  std::shared_ptr<WorkspaceLock> lock_;  // released after db_ is closed
  std::unique_ptr<SqliteDatabase> db_;
};

}  // namespace vantage
