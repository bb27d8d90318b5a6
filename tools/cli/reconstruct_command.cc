// `vantage reconstruct IMAGES_DIR|VIDEO -o OUT_DIR`: photos or a video in,
// poses and a coloured sparse point cloud out
// (pipeline/stages/reconstruct_stage.h).
#include <iostream>
#include <memory>
#include <optional>

#include "ba/bundle_adjustment.h"
#include "io/ply/ply_io.h"
#include "pipeline/base/error.h"
#include "pipeline/base/parallel_for.h"
#include "pipeline/stages/reconstruct_stage.h"
#include "tools/cli/commands.h"
#include "tools/cli/option_parsing.h"
#include "tools/cli/pair_selection_options.h"
#include "tools/render/scene_render.h"

namespace vantage::cli {
namespace {

struct ReconstructArgs {
  ReconstructOptions options;
  std::string intrinsics;
  std::string camera_model;
  PairSelectionArgs pairs;
  std::string refine;
  std::string mapper = "auto";
  int threads = 0;
  uint64_t seed = 0;
  bool quiet = false;
};

void RunReconstruct(ReconstructArgs& args) {
  ReconstructOptions& o = args.options;
  if (!args.intrinsics.empty()) {
    o.features.camera.intrinsics = ParseIntrinsics(args.intrinsics);
    o.features.camera.model = CameraModelId::kPinhole;
  }
  if (!args.camera_model.empty()) {
    o.features.camera.model = ParseImageCameraModel(args.camera_model);
  }
  ApplyPairSelectionArgs(args.pairs, &o.matching);
  if (!args.refine.empty()) {
    // Asked for explicitly: applies to known intrinsics too.
    o.mapper.refine_unknown = ParseIntrinsicsRefinement(args.refine);
    o.mapper.refine_known = o.mapper.refine_unknown;
  }
  const std::optional<MapperChoice> mapper = ParseMapperChoice(args.mapper);
  if (!mapper) {
    throw InputError("--mapper: expected auto, incremental or global, got '" +
                     args.mapper + "'");
  }
  o.mapper_choice = *mapper;
  if (args.threads > 0) {
    o.features.num_threads = args.threads;
    o.matching.num_threads = args.threads;
  }
  // The native bundle adjuster gives the same bits on any thread count.
  o.mapper.ba_threads = ThreadsFor(args.threads, SIZE_MAX);
  o.global_mapper.threads = o.mapper.ba_threads;
  // One seed for every RANSAC: verification mixes it with each pair id,
  // registration with each image id.
  o.matching.verification.seed = args.seed;
  o.mapper.seed = static_cast<int>(args.seed);
  o.progress = args.quiet ? ProgressMode::kQuiet : ProgressMode::kAuto;
  o.write_extra_outputs = [](const Reconstruction& model,
                             const std::string& dir) {
    // One front view: the subject fills the picture (orbit tiles of a
    // facade seen edge-on are mostly background).
    RenderOptions render;
    render.view = RenderView::kFront;
    WriteRenderPng(CloudFromReconstruction(model), &model, render,
                   dir + "/preview.png");
  };
  const ReconstructSummary s = RunReconstruction(o, std::cerr);
  if (!args.quiet) {
    std::cout << "reconstruct: " << s.registered << " / " << s.total_images
              << " images registered, " << s.points << " points, mean "
              << "reprojection error " << s.mean_reprojection_px << " px"
              << (s.num_models > 1
                      ? ", " + std::to_string(s.num_models) + " models"
                      : std::string())
              << "\n";
    std::cout << "reconstruct: point cloud " << s.points_ply << "\n";
    std::cout << "reconstruct: report " << s.output_dir << "/report.json\n";
  }
}

}  // namespace

void RegisterReconstructCommand(CLI::App& app) {
  auto args = std::make_shared<ReconstructArgs>();
  ReconstructOptions& o = args->options;
  CLI::App* cmd = app.add_subcommand(
      "reconstruct",
      "Photos to camera poses and a coloured sparse point cloud (alias "
      "`map`: on an existing workspace only the mapping runs)");
  // `vantage map IMAGES -w WORKSPACE -o OUT --mapper M`: the stages are
  // resumable, so with a workspace that holds the features and matches
  // this is the mapper alone (another mapper on the same matches).
  cmd->alias("map");
  cmd->add_option("IMAGES_DIR", o.image_dir,
                  "Folder of JPEG/PNG/TIFF, or a video file (MP4, MOV, AVI, "
                  "MKV, WebM...: frames chosen by parallax and sharpness)")
      ->required();
  cmd->add_option("-o,--output", o.output_dir, "Output folder (new)")
      ->required();
  cmd->add_option("-w,--workspace", o.workspace,
                  "Workspace to reuse (default: OUT_DIR.workspace)");
  cmd->add_option("--intrinsics", args->intrinsics,
                  "Known intrinsics fx,fy,cx,cy (held fixed unless "
                  "--refine-intrinsics)");
  cmd->add_option("--camera-model", args->camera_model,
                  "PINHOLE, SIMPLE_RADIAL (default) or RADIAL");
  cmd->add_flag("--single-camera", o.features.camera.single_camera,
                "One camera for all images");
  cmd->add_option("--refine-intrinsics", args->refine,
                  "none|focal|focal-distortion|all (default: "
                  "focal-distortion for guessed intrinsics, none for known)");
  AddPairSelectionOptions(cmd, &args->pairs, &o.matching);
  cmd->add_option("--max-features", o.features.sift.max_features,
                  "Strongest keypoint locations kept per image")
      ->capture_default_str();
  cmd->add_option("--max-orientations", o.features.sift.max_orientations,
                  "Descriptors per location, one per orientation peak")
      ->capture_default_str();
  cmd->add_option("--max-image-size", o.features.sift.max_image_size,
                  "Longest image side used for extraction, px")
      ->capture_default_str();
  cmd->add_option("--mapper", args->mapper,
                  "auto (default: global from 100 images, incremental below "
                  "and for videos and sequences; README \"Mappers\"), "
                  "incremental or global (rotation averaging and global "
                  "positioning)");
  cmd->add_option("--video-parallax", o.video.keyframes.target_parallax,
                  "video: keep a frame each time the view moved this "
                  "fraction of the frame's diagonal")
      ->check(CLI::Range(0.005, 0.5))
      ->capture_default_str();
  cmd->add_option("--loss-scale", o.mapper.loss_scale_px,
                  "Where every bundle adjustment's Huber loss bends, px")
      ->check(CLI::PositiveNumber)
      ->capture_default_str();
  cmd->add_option("--threads", args->threads,
                  "Threads for extraction and matching (default: all cores)");
  cmd->add_option("--seed", args->seed,
                  "RANSAC seed: another seed gives another, equally valid "
                  "sample of the result (same seed, same result)")
      ->check(CLI::Range(0, 1 << 30))
      ->capture_default_str();
  cmd->add_flag("--overwrite", o.overwrite,
                "Replace an existing output folder (the workspace is "
                "reused)");
  cmd->add_flag("--ply-with-cameras", o.ply_with_cameras,
                "Also write scene.ply with the points and camera frusta");
  cmd->add_flag("--quiet", args->quiet, "Only warnings and errors");
  AddWaitForWorkspaceFlag(cmd);
  cmd->callback([args] { RunReconstruct(*args); });
}

}  // namespace vantage::cli
