// `vantage features`: lists the images of a folder, skips those already in
// the workspace, extracts the rest in parallel (results in name order) and
// commits each image with its features and camera in one transaction. A bad
// image is reported (name and reason) and the run goes on; it is retried
// by a later run only if its file changed since.
#pragma once

#include <nlohmann/json.hpp>
#include <optional>
#include <ostream>
#include <string>
#include <vector>

#include "features/extraction/sift_extractor.h"
#include "io/workspace/workspace_database.h"
#include "pipeline/base/progress.h"
#include "pipeline/stages/camera_prior.h"
#include "pipeline/stages/image_masks.h"
#include "pipeline/stages/shard_spec.h"

namespace vantage {

struct FeatureStageOptions {
  std::string image_dir;
  std::string workspace;
  // --masks: the mask of image NAME is MASK_DIR/NAME.png, zero = no
  // features there (image_masks.h); empty: every image used whole.
  std::string mask_dir;
  SiftOptions sift;
  CameraOptions camera;
  int num_threads = 2;     // images extracted at once
  bool overwrite = false;  // rebuild an existing workspace from scratch
  // An image with fewer keypoints can never be registered (the mapper's
  // AbsolutePoseOptions::min_inliers, 30, inliers to place an image), so it
  // is recorded as failed with the reason (blank, too small).
  int min_keypoints = 30;
  ProgressMode progress = ProgressMode::kAuto;
  // Set: extract only this shard's block of the folder's images, into
  // WORKSPACE/shards/features-I-of-N (shard_spec.h), for `vantage merge`.
  std::optional<ShardSpec> shard;

  std::string Check() const;  // empty if valid, else what is wrong
  // Everything that changes what is stored for an image (SIFT and camera
  // options; not the threads). A workspace made with other values is
  // refused unless `overwrite`. The stage adds "masks", the digest of the
  // masks' contents (ImageMasks::digest), when images have masks; a
  // workspace whose options differ in that alone is extracted again.
  OptionsFingerprint Fingerprint() const;
};

struct FeatureStageSummary {
  int images_found = 0;      // image files in the folder
  int images_skipped = 0;    // already in the workspace
  int images_extracted = 0;  // by this run
  // Bad images of this run, including those not retried (unchanged since
  // they failed before).
  std::vector<FailedImage> failed;
  int images_in_workspace = 0;
  int cameras_in_workspace = 0;
  // Features per image over the workspace's images.
  int features_min = 0;
  int features_median = 0;
  int features_max = 0;
  int64_t features_total = 0;
  double seconds = 0;
  double peak_memory_mb = 0;
  ImageMasks masks;  // --masks: which images had one, their masked share
  bool reextracted_for_masks = false;  // the masks changed: all redone

  nlohmann::json ToJson() const;
};

// Throws InputError for an unreadable folder, a refused workspace or bad
// options; bad images are not errors. Progress and notes go to `log`; the
// summary is also written to the workspace's report.json ("features").
FeatureStageSummary RunFeatureStage(const FeatureStageOptions& options,
                                    std::ostream& log);

}  // namespace vantage
