// `vantage reconstruct`: features, matching and mapping chained, reusing a
// workspace, and the output folder written all at once: points.ply,
// cameras.ply, sparse/ (COLMAP text), models/N/ for every model and
// report.json. The input is a folder of photos or a video file; a video's
// frames are chosen by parallax and sharpness into the workspace
// (video_frames_stage.h) and reconstructed as a folder of photos from one
// camera, matched with their sequence neighbours.
#pragma once

#include <functional>
#include <ostream>
#include <string>

#include <nlohmann/json.hpp>

#include "pipeline/georeference/georeference.h"
#include "pipeline/sfm/mapper_choice.h"
#include "pipeline/stages/cluster_model_store.h"
#include "pipeline/stages/feature_stage.h"
#include "pipeline/stages/matching_stage.h"
#include "pipeline/stages/video_frames.h"

namespace vantage {

struct ReconstructOptions {
  std::string image_dir;  // a folder of photos, or a video file
  std::string output_dir;
  std::string workspace;  // empty: OUTPUT_DIR.workspace beside the output
  FeatureStageOptions features;  // image_dir/workspace filled in here
  MatchingStageOptions matching;
  MapperOptions mapper;
  MapperChoice mapper_choice = MapperChoice::kAuto;
  GlobalMapperOptions global_mapper;  // for --mapper global (or auto's)
  // A video's frame selection. Its frames share one camera (they carry no
  // EXIF: --single-camera), and `auto` pair selection becomes sequential
  // with `matching.overlap` neighbours.
  VideoFrameOptions video;
  // Georeferencing of the largest model (README "Georeferencing"): the
  // model and points.ply in a local east-north-up frame, points in a
  // projected CRS beside them. Checked before anything runs.
  GeoreferenceOptions georeference;
  bool overwrite = false;         // replace the output folder
  bool ply_with_cameras = false;  // also scene.ply: points and frusta
  ProgressMode progress = ProgressMode::kAuto;
  // Called with the largest model and the staging folder before it is
  // committed, for outputs made outside pipeline/ (the CLI's preview.png);
  // they appear all at once with the rest. May be empty.
  std::function<void(const Reconstruction&, const std::string& dir)>
      write_extra_outputs;

  // Fold WORKSPACE/shards into the workspace first (`vantage merge`): the
  // finish job of a cluster run (cluster_task.h).
  bool merge_shards_first = false;
  std::string Check() const;
};

// The options as every stage sees them: the workspace defaults to
// OUTPUT_DIR.workspace; intrinsics from EXIF are refined like guesses; the
// stages' folders, workspace and progress filled in.
ReconstructOptions ResolveReconstructOptions(const ReconstructOptions& given);

// The mapper's options as report.json gives them; also what a cluster's
// result depends on (cluster_model_store.h), less the thread count.
nlohmann::json MapperOptionsToJson(const ReconstructOptions& options);

// The store of --mapper clustered's cluster results in the workspace,
// for this input and these options (cluster_model_store.h).
ClusterModelStore ClusterStoreFor(const ReconstructOptions& options,
                                  const MapperInput& input);

// Throws InputError unless `dir` is a folder holding at least two images:
// what a run asks before anything is written or submitted.
void CheckImageFolderForReconstruction(const std::string& dir);

struct ReconstructSummary {
  size_t num_models = 0;
  size_t registered = 0;  // in the largest model
  size_t total_images = 0;
  size_t points = 0;
  double mean_reprojection_px = 0;
  std::string output_dir;
  std::string points_ply;
};

// Throws InputError (bad folder, fewer than two images, refused output or
// workspace) or ReconstructionFailure (no model could be built); neither
// leaves an output folder behind.
ReconstructSummary RunReconstruction(const ReconstructOptions& options,
                                     std::ostream& log);

}  // namespace vantage
