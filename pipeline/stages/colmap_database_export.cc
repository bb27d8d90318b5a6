// `vantage export-colmap-db`: the workspace as COLMAP 3.8's database.db.
#include <map>

#include "io/workspace/colmap_database.h"
#include "io/workspace/workspace_database.h"
#include "io/workspace/workspace_report.h"
#include "pipeline/base/error.h"
#include "pipeline/stages/colmap_database_transfer.h"
#include "pipeline/stages/focal_check_stage.h"

namespace vantage {

nlohmann::json ColmapExportSummary::ToJson() const {
  return {{"cameras", cameras},
          {"images", images},
          {"keypoints", keypoints},
          {"images_without_descriptors", images_without_descriptors},
          {"pairs", pairs},
          {"pairs_verified", pairs_verified}};
}

ColmapExportSummary ExportColmapDatabase(const ColmapExportOptions& options) {
  WorkspaceDatabase db(options.workspace,
                       WorkspaceDatabase::OpenMode::kExisting);
  const std::vector<WorkspaceImage> images = db.ReadImages();
  if (images.empty()) {
    throw InputError(options.workspace +
                     ": no images in the workspace (run `vantage features` "
                     "first)");
  }
  const std::vector<PairSummary> pairs = db.ReadPairSummaries();
  int verified = 0;
  for (const PairSummary& p : pairs) {
    verified += IsVerified(p.type) && p.num_inliers > 0;
  }
  if (verified == 0) {
    throw InputError(
        options.workspace + ": no verified image pairs to export (" +
        std::to_string(pairs.size()) + " pairs stored; run `vantage match -w " +
        options.workspace + "` first)");
  }

  ColmapExportSummary summary;
  ColmapDatabaseWriter out(options.output, options.overwrite);
  // The focal lengths the focal check chose, where it replaced a guess:
  // the best start COLMAP can get, and what verification used.
  std::map<CameraId, WorkspaceCamera> cameras;
  for (WorkspaceCamera& c : ReadCalibratedCameras(db)) {
    out.WriteCamera(c.camera, c.prior_focal_length);
    cameras.emplace(c.camera.camera_id, std::move(c));
    ++summary.cameras;
  }
  std::map<ImageId, const WorkspaceCamera*> camera_of;
  for (const WorkspaceImage& image : images) {
    // Our ids are COLMAP's: both count from 1, and pair ids agree.
    out.WriteImage({image.image_id, image.name, image.camera_id});
    const std::vector<Keypoint> keypoints = db.ReadKeypoints(image.image_id);
    out.WriteKeypoints(image.image_id, keypoints);
    const Descriptors descriptors = db.ReadDescriptors(image.image_id);
    out.WriteDescriptors(image.image_id, descriptors);
    summary.images_without_descriptors += descriptors.rows() == 0;
    summary.keypoints += static_cast<long long>(keypoints.size());
    camera_of[image.image_id] = &cameras.at(image.camera_id);
    ++summary.images;
  }
  for (const PairSummary& p : pairs) {
    out.WriteMatches(p.pair_id, db.ReadMatches(p.pair_id));
    const std::optional<TwoViewGeometry> geometry =
        db.ReadTwoViewGeometry(p.pair_id);
    const auto [id1, id2] = ImageIdsFromPairId(p.pair_id);
    ColmapDbTwoViewGeometry g;
    g.image_id1 = id1;
    g.image_id2 = id2;
    if (geometry && IsVerified(geometry->type)) {
      // Only verified pairs carry inliers: COLMAP's mapper uses every row
      // with enough of them, whatever its configuration, so a pair we
      // rejected (chance inliers, an undetermined pose) must have none.
      g = ColmapTwoViewGeometryOf(id1, id2, *geometry);
      const WorkspaceCamera& c1 = *camera_of.at(id1);
      const WorkspaceCamera& c2 = *camera_of.at(id2);
      if (c1.prior_focal_length && c2.prior_focal_length) {
        g.H = HomographyToPixels(geometry->H, c1.camera, c2.camera);
      }
      ++summary.pairs_verified;
    }
    // The pair's stored type, as COLMAP's configuration (numbered alike).
    g.config = static_cast<int>(p.type);
    out.WriteTwoViewGeometry(g);
    ++summary.pairs;
  }
  out.Commit();
  nlohmann::json report = summary.ToJson();
  report["output"] = options.output;
  UpdateWorkspaceReport(options.workspace, "export_colmap_db", report);
  return summary;
}

}  // namespace vantage
