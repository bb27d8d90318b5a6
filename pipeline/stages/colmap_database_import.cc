// `vantage import-colmap-db`: COLMAP's (or hloc's) database.db as a new
// workspace whose features and matches the stages keep.
#include <algorithm>
#include <cmath>
#include <filesystem>
#include <map>
#include <opencv2/core.hpp>

#include "features/extraction/sift_extractor.h"
#include "io/files/staged_output_folder.h"
#include "io/images/image_reader.h"
#include "io/workspace/colmap_database.h"
#include "io/workspace/workspace_database.h"
#include "io/workspace/workspace_report.h"
#include "pipeline/base/error.h"
#include "pipeline/stages/colmap_database_transfer.h"

namespace vantage {
namespace {

namespace fs = std::filesystem;

// Pairs written per transaction (the workspace's batch, as matching's).
constexpr size_t kPairBatch = 500;

// COLMAP's TwoViewGeometry::ConfigurationType as ours. 0..5 are numbered
// alike; PLANAR_OR_PANORAMIC (6) is planar to us; a WATERMARK (7), which
// COLMAP's mapper leaves out by default, is degenerate; MULTIPLE (8), several
// motions of which COLMAP kept the main one, is uncalibrated.
TwoViewGeometryType TypeOfConfig(int config, const std::string& path,
                                 PairId pair_id) {
  switch (config) {
    case 0:
    case 1:
    case 2:
    case 3:
    case 4:
    case 5:
      return static_cast<TwoViewGeometryType>(config);
    case 6:
      return TwoViewGeometryType::kPlanar;
    case 7:
      return TwoViewGeometryType::kDegenerate;
    case 8:
      return TwoViewGeometryType::kUncalibrated;
    default:
      throw InputError(path + ": two_view_geometries of pair " +
                       std::to_string(pair_id) + ": unknown config " +
                       std::to_string(config));
  }
}

void CheckIndices(const std::vector<FeatureMatch>& matches, size_t n1,
                  size_t n2, const std::string& path, const char* table,
                  PairId pair_id) {
  for (const FeatureMatch& m : matches) {
    if (m.idx1 >= n1 || m.idx2 >= n2) {
      throw InputError(path + ": " + table + " of pair " +
                       std::to_string(pair_id) + ": keypoint index " +
                       std::to_string(m.idx1 >= n1 ? m.idx1 : m.idx2) +
                       " past the image's " +
                       std::to_string(m.idx1 >= n1 ? n1 : n2) + " keypoints");
    }
  }
}

}  // namespace

nlohmann::json ColmapImportSummary::ToJson() const {
  return {{"cameras", cameras},
          {"images", images},
          {"keypoints", keypoints},
          {"images_with_descriptors", images_with_descriptors},
          {"pairs", pairs},
          {"pairs_verified", pairs_verified},
          {"inliers", inliers},
          {"user_version", user_version},
          {"colours_from_images", colours}};
}

ColmapImportSummary ImportColmapDatabase(const ColmapImportOptions& options) {
  // What can be checked before a byte is written is: the schema, the
  // cameras, the images (and their photos, when given). The rest is checked
  // as it is copied into the staging folder, which any error removes.
  ColmapDatabaseReader colmap(options.database);
  const std::string& path = colmap.path();
  const std::vector<ColmapDbCamera> cameras = colmap.ReadCameras();
  const std::vector<ColmapDbImage> images = colmap.ReadImages();
  if (images.empty()) throw InputError(path + ": no images");
  std::map<CameraId, const ColmapDbCamera*> camera_by_id;
  for (const ColmapDbCamera& c : cameras) {
    camera_by_id[c.camera.camera_id] = &c;
  }
  for (const ColmapDbImage& image : images) {
    if (!camera_by_id.count(image.camera_id)) {
      throw InputError(path + ": image " + image.name + " has camera " +
                       std::to_string(image.camera_id) +
                       ", which is not in cameras");
    }
    if (!options.image_dir.empty() &&
        !fs::is_regular_file(fs::path(options.image_dir) / image.name)) {
      throw InputError(options.image_dir + ": no image " + image.name +
                       " (named in " + path + ")");
    }
  }

  ColmapImportSummary summary;
  summary.user_version = colmap.user_version();
  summary.colours = !options.image_dir.empty();
  StagedOutputFolder folder(options.workspace, options.overwrite);
  {
    WorkspaceDatabase db(folder.path(), WorkspaceDatabase::OpenMode::kCreate);
    db.WriteMeta(kImportedFromKey,
                 nlohmann::json{
                     {"colmap_database", fs::absolute(path).lexically_normal()},
                     {"user_version", summary.user_version}}
                     .dump());
    if (!options.image_dir.empty()) {
      db.WriteMeta("image_dir", fs::absolute(options.image_dir).string());
    }

    // Images in COLMAP's id order get our ids 1, 2, ... in the same order,
    // so each pair keeps its first and second image (no match swaps).
    std::map<ImageId, ImageId> our_id;
    std::map<ImageId, size_t> keypoint_count;            // by COLMAP's id
    std::map<ImageId, const ColmapDbCamera*> camera_of;  // by COLMAP's id
    std::map<CameraId, bool> camera_written;
    for (const ColmapDbImage& image : images) {
      const ColmapDbCamera& c = *camera_by_id.at(image.camera_id);
      ImageFeatures features;
      features.keypoints = colmap.ReadKeypoints(image.image_id);
      if (std::optional<Descriptors> d =
              colmap.ReadDescriptors(image.image_id)) {
        if (d->rows() != 0 &&
            d->rows() != static_cast<Eigen::Index>(features.keypoints.size())) {
          throw InputError(path + ": image " + image.name + ": " +
                           std::to_string(d->rows()) + " descriptors for " +
                           std::to_string(features.keypoints.size()) +
                           " keypoints");
        }
        features.descriptors = std::move(*d);
        summary.images_with_descriptors += features.descriptors.rows() > 0;
      }
      if (!options.image_dir.empty()) {
        const std::string file =
            (fs::path(options.image_dir) / image.name).string();
        ImageInfo info;
        const cv::Mat pixels = ReadImage(file, &info);
        if (pixels.cols != c.camera.width || pixels.rows != c.camera.height) {
          throw InputError(file + ": " + std::to_string(pixels.cols) + " x " +
                           std::to_string(pixels.rows) + " pixels, but " +
                           path + " says " + std::to_string(c.camera.width) +
                           " x " + std::to_string(c.camera.height));
        }
        for (Keypoint& k : features.keypoints) {
          k.color = ColourAt(pixels, k.x, k.y);
        }
      }
      WorkspaceCamera camera;
      camera.camera = c.camera;
      camera.prior_focal_length = c.prior_focal_length;
      camera.grouping_key =
          "colmap camera " + std::to_string(c.camera.camera_id);
      WorkspaceImage row;
      row.name = image.name;
      row.camera_id = c.camera.camera_id;
      row.width = c.camera.width;
      row.height = c.camera.height;
      row.exif_json = "{}";
      const bool first = !camera_written[c.camera.camera_id];
      our_id[image.image_id] =
          db.AddImage(first ? &camera : nullptr, row, features);
      camera_written[c.camera.camera_id] = true;
      keypoint_count[image.image_id] = features.keypoints.size();
      camera_of[image.image_id] = &c;
      summary.keypoints += static_cast<long long>(features.keypoints.size());
      ++summary.images;
    }
    summary.cameras = static_cast<int>(camera_written.size());

    std::vector<PairResult> batch;
    colmap.ForEachTwoViewGeometry([&](const ColmapDbTwoViewGeometry& g) {
      const PairId colmap_pair = PairIdFromImageIds(g.image_id1, g.image_id2);
      if (!our_id.count(g.image_id1) || !our_id.count(g.image_id2)) {
        throw InputError(path + ": two_view_geometries of pair " +
                         std::to_string(colmap_pair) +
                         ": an image that is not in images");
      }
      const size_t n1 = keypoint_count.at(g.image_id1);
      const size_t n2 = keypoint_count.at(g.image_id2);
      PairResult r;
      r.pair_id =
          PairIdFromImageIds(our_id.at(g.image_id1), our_id.at(g.image_id2));
      CheckIndices(g.inlier_matches, n1, n2, path, "two_view_geometries",
                   colmap_pair);
      r.matches = colmap.ReadMatches(colmap_pair);
      CheckIndices(r.matches, n1, n2, path, "matches", colmap_pair);
      if (r.matches.empty()) r.matches = g.inlier_matches;
      TwoViewGeometry& t = r.geometry;
      t.type = TypeOfConfig(g.config, path, colmap_pair);
      if (IsVerified(t.type) && g.inlier_matches.empty()) {
        t.type = TwoViewGeometryType::kDegenerate;  // nothing to map with
      }
      if (t.type == TwoViewGeometryType::kDegenerate) {
        t.rejection = PairRejection::kTooFewInliers;
      }
      t.inlier_matches = g.inlier_matches;
      t.E = g.E;
      t.F = g.F;
      t.H = g.H;
      const int inliers = static_cast<int>(g.inlier_matches.size());
      switch (t.type) {
        case TwoViewGeometryType::kCalibrated:
          t.num_inliers_E = inliers;
          break;
        case TwoViewGeometryType::kUncalibrated:
          t.num_inliers_F = inliers;
          break;
        case TwoViewGeometryType::kPlanar:
        case TwoViewGeometryType::kPanoramic:
          t.num_inliers_H = inliers;
          break;
        default:
          break;
      }
      const ColmapDbCamera& c1 = *camera_of.at(g.image_id1);
      const ColmapDbCamera& c2 = *camera_of.at(g.image_id2);
      if (c1.prior_focal_length && c2.prior_focal_length) {
        t.H = HomographyToNormalized(g.H, c1.camera, c2.camera);
      }
      t.has_relative_pose = g.has_relative_pose && IsVerified(t.type);
      t.R = g.R;
      t.t = g.t;
      if (IsVerified(t.type)) {
        ++summary.pairs_verified;
        summary.inliers += inliers;
      }
      ++summary.pairs;
      batch.push_back(std::move(r));
      if (batch.size() == kPairBatch) {
        db.WritePairResults(batch);
        batch.clear();
      }
    });
    db.WritePairResults(batch);
  }
  if (summary.pairs_verified == 0) {
    throw InputError(path + ": no verified image pairs (" +
                     std::to_string(summary.pairs) +
                     " rows in two_view_geometries; run COLMAP's matcher "
                     "first)");
  }
  nlohmann::json report = summary.ToJson();
  report["database"] = path;
  UpdateWorkspaceReport(folder.path(), "import_colmap_db", report);
  folder.Commit();
  return summary;
}

}  // namespace vantage
