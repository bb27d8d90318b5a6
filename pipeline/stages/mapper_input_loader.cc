#include "pipeline/stages/mapper_input_loader.h"

#include "pipeline/stages/camera_prior.h"
#include "pipeline/stages/focal_check_stage.h"

namespace vantage {

MapperInput LoadMapperInput(WorkspaceDatabase& db) {
  MapperInput input;
  for (const WorkspaceCamera& wc : ReadCalibratedCameras(db)) {
    input.cameras[wc.camera.camera_id] = wc.camera;
    input.prior_focal_known[wc.camera.camera_id] = wc.prior_focal_length;
    input.calibration_given[wc.camera.camera_id] =
        wc.grouping_key == kGivenIntrinsicsKey;
  }
  for (const WorkspaceImage& wi : db.ReadImages()) {
    MapperImage image;
    image.image_id = wi.image_id;
    image.name = wi.name;
    image.camera_id = wi.camera_id;
    image.keypoints = db.ReadKeypoints(wi.image_id);
    input.images.push_back(std::move(image));
  }
  for (const PairSummary& summary : db.ReadPairSummaries()) {
    if (!IsVerified(summary.type) || summary.num_inliers == 0) continue;
    auto geometry = db.ReadTwoViewGeometry(summary.pair_id);
    if (!geometry) continue;
    MapperPair pair;
    std::tie(pair.image_id1, pair.image_id2) =
        ImageIdsFromPairId(summary.pair_id);
    pair.geometry = std::move(*geometry);
    input.pairs.push_back(std::move(pair));
  }
  return input;
}

}  // namespace vantage
