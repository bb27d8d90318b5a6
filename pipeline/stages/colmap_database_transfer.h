// A workspace to and from COLMAP 3.8's database.db
// (io/workspace/colmap_database.h holds the file itself):
//  - export: our cameras (with the focal lengths the focal check chose),
//    images, keypoints, descriptors, raw matches and verified two-view
//    geometries, so that `colmap mapper` maps our features and matches
//    without matching again;
//  - import: COLMAP's (or hloc's) cameras, images, keypoints, descriptors
//    when there are any, raw matches and two-view geometries into a new
//    workspace marked as imported (meta "imported_from"), whose features
//    and matches the stages then keep: `vantage map` maps them.
#pragma once

#include <nlohmann/json.hpp>
#include <string>

namespace vantage {

struct ColmapExportOptions {
  std::string workspace;
  std::string output;  // the database file to write
  bool overwrite = false;
};

struct ColmapExportSummary {
  int cameras = 0;
  int images = 0;
  long long keypoints = 0;
  int images_without_descriptors = 0;
  int pairs = 0;           // rows of two_view_geometries (and of matches)
  int pairs_verified = 0;  // with inliers COLMAP's mapper uses
  nlohmann::json ToJson() const;
};

// Throws InputError naming the workspace when it is none, holds no images
// or no verified pairs (nothing for COLMAP's mapper), or the output exists
// without `overwrite`; IoError when the system refuses. The output appears
// complete or not at all.
ColmapExportSummary ExportColmapDatabase(const ColmapExportOptions& options);

struct ColmapImportOptions {
  std::string database;   // COLMAP's database.db
  std::string workspace;  // the new workspace folder
  // Optional: the photos, to give keypoints their colours (COLMAP keeps
  // none) and to record the folder; every image must be found there.
  std::string image_dir;
  bool overwrite = false;  // replace an existing workspace folder
};

struct ColmapImportSummary {
  int cameras = 0;
  int images = 0;
  long long keypoints = 0;
  int images_with_descriptors = 0;
  int pairs = 0;
  int pairs_verified = 0;
  long long inliers = 0;
  int user_version = 0;  // PRAGMA user_version of the file
  bool colours = false;  // sampled from image_dir
  nlohmann::json ToJson() const;
};

// Throws InputError naming the file for anything not COLMAP 3.8's schema
// (io/workspace/colmap_database.h), a camera model we lack, damaged
// blobs, a match index past an image's keypoints, no verified pair, or an
// image missing from `image_dir`; the workspace folder is written whole
// or not at all (a staging folder renamed at the end).
ColmapImportSummary ImportColmapDatabase(const ColmapImportOptions& options);

// The meta key marking an imported workspace (its value: the source).
inline constexpr const char* kImportedFromKey = "imported_from";

}  // namespace vantage
