// `vantage features IMAGES_DIR -w WORKSPACE`: SIFT features of every image
// into the resumable workspace (pipeline/stages/feature_stage.h does the work).
#include <array>
#include <cmath>
#include <iostream>
#include <memory>
#include <sstream>
#include <string>

#include "pipeline/base/error.h"
#include "pipeline/stages/feature_stage.h"
#include "pipeline/stages/shard_spec.h"
#include "tools/cli/commands.h"
#include "tools/cli/option_parsing.h"

namespace vantage::cli {
namespace {

struct FeaturesArgs {
  FeatureStageOptions stage;
  std::string intrinsics;
  std::string camera_model;
  std::string shard;
  bool quiet = false;
};

void PrintSummary(const FeatureStageSummary& s) {
  std::cout << "features: " << s.images_found << " images found, "
            << s.images_extracted << " extracted, " << s.images_skipped
            << " skipped (already extracted), " << s.failed.size()
            << " failed, in " << FormatDuration(s.seconds) << "\n";
  std::cout << "features: workspace holds " << s.images_in_workspace << " image"
            << (s.images_in_workspace == 1 ? "" : "s") << ", "
            << s.cameras_in_workspace << " camera"
            << (s.cameras_in_workspace == 1 ? "" : "s")
            << "; features per image min " << s.features_min << ", median "
            << s.features_median << ", max " << s.features_max << "\n";
  for (const FailedImage& f : s.failed) {
    std::cout << "features: failed " << f.name << ": " << f.reason << "\n";
  }
  if (!s.masks.dir.empty()) {
    double sum = 0;
    for (const auto& [name, share] : s.masks.masked_share) sum += share;
    const size_t masked = s.masks.masked_share.size();
    std::cout << "features: masks: " << masked << " image"
              << (masked == 1 ? "" : "s") << " with a mask (mean "
              << static_cast<int>(
                     std::lround(masked > 0 ? 100 * sum / masked : 0.0))
              << "% ignored), " << s.masks.images_without_mask
              << " without (used whole)\n";
  }
  std::cout << "features: peak memory " << static_cast<int>(s.peak_memory_mb)
            << " MB\n";
}

void RunFeatures(FeaturesArgs& args) {
  FeatureStageOptions& stage = args.stage;
  if (!args.intrinsics.empty()) {
    stage.camera.intrinsics = ParseIntrinsics(args.intrinsics);
  }
  if (!args.camera_model.empty()) {
    stage.camera.model = ParseImageCameraModel(args.camera_model);
  } else if (stage.camera.intrinsics) {
    stage.camera.model = CameraModelId::kPinhole;
  }
  if (!args.shard.empty()) stage.shard = ParseShardSpec(args.shard);
  stage.progress = args.quiet ? ProgressMode::kQuiet : ProgressMode::kAuto;
  const FeatureStageSummary summary = RunFeatureStage(stage, std::cerr);
  if (!args.quiet) PrintSummary(summary);
}

}  // namespace

void RegisterFeaturesCommand(CLI::App& app) {
  auto args = std::make_shared<FeaturesArgs>();
  FeatureStageOptions& stage = args->stage;
  CLI::App* cmd =
      app.add_subcommand("features",
                         "Extract SIFT features of a folder of images into a "
                         "resumable workspace");
  cmd->add_option("IMAGES_DIR", stage.image_dir, "Folder of JPEG/PNG/TIFF")
      ->required();
  cmd->add_option("-w,--workspace", stage.workspace,
                  "Workspace folder (created if missing; database.db)")
      ->required();
  cmd->add_option("--intrinsics", args->intrinsics,
                  "Known intrinsics fx,fy,cx,cy: one PINHOLE camera");
  cmd->add_option("--camera-model", args->camera_model,
                  "PINHOLE, SIMPLE_RADIAL (default) or RADIAL");
  cmd->add_flag("--single-camera", stage.camera.single_camera,
                "One camera for all images (from the first image's EXIF)");
  AddMasksOption(cmd, &stage.mask_dir);
  cmd->add_option("--max-features", stage.sift.max_features,
                  "Strongest keypoint locations kept per image")
      ->capture_default_str();
  cmd->add_option("--max-orientations", stage.sift.max_orientations,
                  "Descriptors per location, one per orientation peak")
      ->capture_default_str();
  cmd->add_option("--max-image-size", stage.sift.max_image_size,
                  "Longest image side used for extraction, px")
      ->capture_default_str();
  cmd->add_option("--threads", stage.num_threads, "Images extracted at once")
      ->capture_default_str();
  cmd->add_option("--shard", args->shard,
                  "I/N: extract only the I-th of N blocks of the images (0 "
                  "<= I < N) into WORKSPACE/shards/features-I-of-N, for "
                  "`vantage merge` (README \"Running on a cluster\")");
  cmd->add_flag("--overwrite", stage.overwrite,
                "Rebuild an existing workspace from scratch");
  cmd->add_flag("--quiet", args->quiet,
                "Only warnings (bad images) and errors");
  AddWaitForWorkspaceFlag(cmd);
  cmd->callback([args] { RunFeatures(*args); });
}

}  // namespace vantage::cli
