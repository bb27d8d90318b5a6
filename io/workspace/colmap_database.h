// COLMAP 3.8's `database.db` (src/base/database.cc), read and written as
// plain data: what `vantage import-colmap-db` and `export-colmap-db` move
// between COLMAP (or hloc) and a Vantage workspace.
//
// Tables and blob layouts, as COLMAP 3.8 makes them (all blobs row-major,
// little-endian, their shape in the row's `rows` and `cols` columns):
//   cameras              camera_id, model (SIMPLE_PINHOLE 0, PINHOLE 1,
//                        SIMPLE_RADIAL 2, RADIAL 3, ...), width, height,
//                        params (float64), prior_focal_length
//   images               image_id, name, camera_id, prior_q*, prior_t*
//   keypoints            image_id, rows, cols, data: float32 x, y (2
//                        columns: hloc), + scale, orientation (4), or + the
//                        affine shape a11, a12, a21, a22 (6: COLMAP 3.8)
//   descriptors          image_id, rows, cols (128), data (uint8)
//   matches              pair_id, rows, cols (2), data (uint32 idx1, idx2)
//   two_view_geometries  pair_id, rows, cols, data (inlier matches as in
//                        matches), config, F, E, H (3x3 float64), qvec
//                        (w, x, y, z), tvec (float64): the relative pose
// pair_id = image_id1 * 2147483647 + image_id2 with image_id1 < image_id2,
// as in the workspace (PairIdFromImageIds).
//
// Which schema this is: COLMAP 3.8 keeps no schema-version table. It sets
// `PRAGMA user_version` to 3800 whenever it opens a file, but hloc (and
// COLMAP's own scripts/python/database.py) leave it 0, and COLMAP upgrades
// older files in place when it opens them. So the schema is recognised by
// its structure: every table and column read here must exist with its
// name, and the layout of later COLMAPs (3.12 on: `rigs` and `frames`
// tables, images as frames of camera rigs, which 3.8's tables cannot say)
// is refused, as is a file from before 3.8's `two_view_geometries`. Every
// refusal is an InputError naming the file and what differs.
#pragma once

#include <Eigen/Core>
#include <functional>
#include <memory>
#include <optional>
#include <string>
#include <vector>

#include "io/workspace/workspace_database.h"
#include "pipeline/model/camera_model.h"
#include "pipeline/model/feature_types.h"
#include "pipeline/model/types.h"

namespace vantage {

class SqliteDatabase;

struct ColmapDbCamera {
  Camera camera;  // SIMPLE_PINHOLE is read as a PINHOLE with fx = fy
  bool prior_focal_length = false;
};

struct ColmapDbImage {
  ImageId image_id = 0;
  std::string name;
  CameraId camera_id = 0;
};

// One row of two_view_geometries, with COLMAP's conventions: F and H act
// on pixels, E on normalised coordinates, x2 = R x1 + t.
struct ColmapDbTwoViewGeometry {
  ImageId image_id1 = 0;  // image_id1 < image_id2
  ImageId image_id2 = 0;
  int config = 0;  // COLMAP's TwoViewGeometry::ConfigurationType
  std::vector<FeatureMatch> inlier_matches;
  Eigen::Matrix3d F = Eigen::Matrix3d::Zero();
  Eigen::Matrix3d E = Eigen::Matrix3d::Zero();
  Eigen::Matrix3d H = Eigen::Matrix3d::Zero();
  // Set when the row holds a pose (qvec of unit norm, tvec not zero):
  // hloc writes an identity qvec and a zero tvec for "no pose".
  bool has_relative_pose = false;
  Eigen::Matrix3d R = Eigen::Matrix3d::Identity();
  Eigen::Vector3d t = Eigen::Vector3d::Zero();
};

// COLMAP's H acts on pixels; ours, when both focal lengths are known, on
// normalised coordinates (feature_types.h). The conversions use the
// pinhole part of the intrinsics, so they are exact without distortion.
Eigen::Matrix3d HomographyToPixels(const Eigen::Matrix3d& normalized,
                                   const Camera& camera1,
                                   const Camera& camera2);
Eigen::Matrix3d HomographyToNormalized(const Eigen::Matrix3d& pixels,
                                       const Camera& camera1,
                                       const Camera& camera2);

// The row of one of our verified pairs (image_id1 < image_id2): its type
// as the configuration, its inliers, F, E, H and relative pose as they
// are. H stays ours, on normalised coordinates when both focal lengths
// are known: the caller turns it into pixels with HomographyToPixels.
ColmapDbTwoViewGeometry ColmapTwoViewGeometryOf(
    ImageId image_id1, ImageId image_id2, const TwoViewGeometry& geometry);

class ColmapDatabaseReader {
 public:
  // Opens `path` read-only and checks its schema (above). Throws InputError
  // "PATH: ..." when it is not a SQLite file, is damaged, is a Vantage
  // workspace, or is not COLMAP 3.8's schema.
  explicit ColmapDatabaseReader(const std::string& path);
  ~ColmapDatabaseReader();
  ColmapDatabaseReader(const ColmapDatabaseReader&) = delete;
  ColmapDatabaseReader& operator=(const ColmapDatabaseReader&) = delete;

  const std::string& path() const { return path_; }
  int user_version() const { return user_version_; }

  // By id. Throws InputError for a camera model Vantage does not have or
  // a parameter count that does not fit the model.
  std::vector<ColmapDbCamera> ReadCameras();
  std::vector<ColmapDbImage> ReadImages();  // by image id
  // Empty when the image has no keypoints row. Throws InputError for a
  // blob whose size is not rows x cols x 4 or a column count COLMAP does
  // not write (2, 4 or 6).
  std::vector<Keypoint> ReadKeypoints(ImageId image_id);
  // nullopt when there are none to use: no row (hloc writes none), or not
  // 128 uint8 columns (another descriptor than SIFT).
  std::optional<Descriptors> ReadDescriptors(ImageId image_id);
  // The raw matches of a pair (before verification); empty if none.
  std::vector<FeatureMatch> ReadMatches(PairId pair_id);
  // Every row of two_view_geometries in pair id order, one at a time.
  void ForEachTwoViewGeometry(
      const std::function<void(const ColmapDbTwoViewGeometry&)>& visit);

 private:
  void CheckSchema();

  std::string path_;
  std::unique_ptr<SqliteDatabase> db_;
  int user_version_ = 0;
  bool has_matches_ = false;
  bool has_descriptors_ = false;
};

// Writes a new COLMAP 3.8 database at PATH: everything goes to a temporary
// name beside it in one transaction, and Commit() renames it over PATH, so
// PATH is complete or untouched. Without Commit() (an exception on the
// way) the temporary file is removed. Throws IoError when the system
// refuses, InputError when PATH exists and `overwrite` is false.
class ColmapDatabaseWriter {
 public:
  ColmapDatabaseWriter(const std::string& path, bool overwrite);
  ~ColmapDatabaseWriter();
  ColmapDatabaseWriter(const ColmapDatabaseWriter&) = delete;
  ColmapDatabaseWriter& operator=(const ColmapDatabaseWriter&) = delete;

  // Throws InputError for a model COLMAP has no id for (BAL).
  void WriteCamera(const Camera& camera, bool prior_focal_length);
  void WriteImage(const ColmapDbImage& image);
  // 6 columns: x, y and the affine shape of scale and orientation.
  void WriteKeypoints(ImageId image_id, const std::vector<Keypoint>& keypoints);
  void WriteDescriptors(ImageId image_id, const Descriptors& descriptors);
  void WriteMatches(PairId pair_id, const std::vector<FeatureMatch>& matches);
  void WriteTwoViewGeometry(const ColmapDbTwoViewGeometry& geometry);
  void Commit();

 private:
  std::string path_;
  std::string tmp_path_;
  std::unique_ptr<SqliteDatabase> db_;
  bool committed_ = false;
};

}  // namespace vantage
