// `vantage reconstruct IMAGES_DIR|VIDEO -o OUT_DIR`: photos or a video in,
// poses and a coloured sparse point cloud out
// (pipeline/stages/reconstruct_stage.h).
#include <filesystem>
#include <iostream>
#include <memory>
#include <optional>
#include <set>
#include <string>
#include <vector>

#include "ba/bundle_adjustment.h"
#include "io/ply/ply_io.h"
#include "pipeline/base/error.h"
#include "pipeline/base/parallel_for.h"
#include "pipeline/stages/cluster_task.h"
#include "pipeline/stages/reconstruct_stage.h"
#include "tools/cli/cli_main.h"
#include "tools/cli/commands.h"
#include "tools/cli/option_parsing.h"
#include "tools/cli/pair_selection_options.h"
#include "tools/cluster/slurm_run.h"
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
  std::string cluster_task;  // one job of a --slurm run
  bool slurm = false;
  std::string slurm_args;
  int shards = 8;
  int retries = 2;
  bool no_wait = false;
  std::string georeference;  // gps, or empty
  std::string gcp_checks;    // NAME,NAME
};

// --georeference gps | --gcp FILE [--gcp-check NAME,...] into the options.
void ApplyGeoreferenceArgs(const ReconstructArgs& args,
                           GeoreferenceOptions* g) {
  const bool gcp = !g->gcp_file.empty();
  if (!args.georeference.empty() && args.georeference != "gps" &&
      args.georeference != "gcp") {
    throw InputError(
        "--georeference: expected gps (or gcp with --gcp FILE), "
        "got '" +
        args.georeference + "'");
  }
  if (args.georeference == "gps" && gcp) {
    throw InputError(
        "--georeference gps and --gcp: choose one (ground "
        "control points, when you have them, are the better "
        "georeference)");
  }
  if (args.georeference == "gcp" && !gcp) {
    throw InputError("--georeference gcp needs --gcp FILE");
  }
  g->method = gcp                          ? GeoreferenceMethod::kGcp
              : args.georeference == "gps" ? GeoreferenceMethod::kGps
                                           : GeoreferenceMethod::kNone;
  std::string rest = args.gcp_checks;
  while (!rest.empty()) {
    const size_t comma = rest.find(',');
    const std::string name = rest.substr(0, comma);
    if (!name.empty()) g->gcp_checks.insert(name);
    rest = comma == std::string::npos ? "" : rest.substr(comma + 1);
  }
}

// The command line a --slurm run's jobs run: this one without the options
// that drive the submission (and without --quiet: the jobs add it).
std::vector<std::string> JobArguments() {
  const std::set<std::string> with_value = {"--slurm-args", "--shards",
                                            "--retries"};
  const std::set<std::string> flags = {"--slurm", "--no-wait", "--quiet"};
  std::vector<std::string> out;
  const std::vector<std::string>& in = CommandLineArguments();
  for (size_t i = 0; i < in.size(); ++i) {
    const std::string name = in[i].substr(0, in[i].find('='));
    if (flags.count(in[i])) continue;
    if (with_value.count(name)) {
      if (name == in[i]) ++i;  // "--shards 8", not "--shards=8"
      continue;
    }
    out.push_back(in[i]);
  }
  return out;
}

// The program jobs run: `vantage` beside this binary (vantage-full), else
// this binary itself.
std::string ThisProgram() {
  const std::filesystem::path self =
      std::filesystem::read_symlink("/proc/self/exe");
  const std::filesystem::path launcher = self.parent_path() / "vantage";
  return std::filesystem::exists(launcher) ? launcher.string() : self.string();
}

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
    throw InputError(
        "--mapper: expected auto, incremental, global or clustered, got '" +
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
  ApplyGeoreferenceArgs(args, &o.georeference);
  // The final adjustment with the GCPs refines what the mapper refined.
  o.georeference.refine_intrinsics = o.features.camera.intrinsics
                                         ? o.mapper.refine_known
                                         : o.mapper.refine_unknown;
  o.georeference.loss_scale_px = o.mapper.loss_scale_px;
  o.georeference.threads = o.mapper.ba_threads;
  o.georeference.seed = static_cast<uint32_t>(args.seed);
  o.write_extra_outputs = [](const Reconstruction& model,
                             const std::string& dir) {
    // One front view: the subject fills the picture (orbit tiles of a
    // facade seen edge-on are mostly background).
    RenderOptions render;
    render.view = RenderView::kFront;
    WriteRenderPng(CloudFromReconstruction(model), &model, render,
                   dir + "/preview.png");
  };
  if (!args.cluster_task.empty()) {
    const ClusterTask task = ParseClusterTask(args.cluster_task);
    if (task.kind != ClusterTask::Kind::kFinish) {
      RunClusterTask(o, task, std::cerr);
      return;
    }
    o.merge_shards_first = true;
  }
  if (args.slurm) {
    CheckClusterInput(o.image_dir);  // before anything is submitted
    cluster::SlurmRunOptions slurm;
    slurm.vantage = ThisProgram();
    slurm.arguments = JobArguments();
    slurm.workspace = ResolveReconstructOptions(o).workspace;
    slurm.output_dir = o.output_dir;
    slurm.overwrite = o.overwrite;
    slurm.shards = args.shards;
    // The clusters as their own jobs: how many the partition makes is
    // known only after matching, a bound from the folder's size now.
    slurm.cluster_tasks = ClusterTaskCount(o);
    slurm.sbatch_arguments = args.slurm_args;
    slurm.retries = args.retries;
    slurm.wait = !args.no_wait;
    slurm.quiet = args.quiet;
    cluster::RunOnSlurm(slurm, std::cerr);
    if (slurm.wait && !args.quiet) {
      std::cout << "reconstruct: done on Slurm; output " << o.output_dir
                << " (report " << o.output_dir << "/report.json)\n";
    }
    return;
  }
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
  AddMasksOption(cmd, &o.features.mask_dir);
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
                  "incremental, global (rotation averaging and global "
                  "positioning) or clustered (the global mapper on "
                  "overlapping clusters of the view graph, merged)");
  cmd->add_option("--cluster-images", o.global_mapper.cluster_images,
                  "clustered: images per cluster, before the overlap")
      ->capture_default_str();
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
  cmd->add_option("--georeference", args->georeference,
                  "gps: the model in metres in a local east-north-up frame "
                  "from the images' EXIF GPS (README \"Georeferencing\")");
  cmd->add_option("--gps-inlier-m", o.georeference.gps_inlier_m,
                  "GPS: a camera within this many metres of its fix after "
                  "the fit is an inlier")
      ->capture_default_str();
  cmd->add_option("--gcp", o.georeference.gcp_file,
                  "Ground control points, OpenDroneMap's gcp_list.txt: "
                  "georeference by them (a final adjustment holds them)");
  cmd->add_option("--gcp-check", args->gcp_checks,
                  "GCP names (comma separated) kept as check points: not "
                  "in the fit, their residuals reported");
  cmd->add_option("--gcp-sigma", o.georeference.gcp_sigma_m,
                  "Standard deviation of each surveyed GCP coordinate, "
                  "metres (the prior of the final adjustment)")
      ->capture_default_str();
  cmd->add_option("--gcp-inlier-m", o.georeference.gcp_inlier_m,
                  "GCPs: a control point within this many metres of its "
                  "surveyed position after the similarity is an inlier")
      ->capture_default_str();
  cmd->add_option("--crs", o.georeference.crs,
                  "Projected CRS of points_projected.ply, e.g. EPSG:25833 "
                  "(default: the UTM zone of the origin)");
  cmd->add_flag("--quiet", args->quiet, "Only warnings and errors");
  cmd->add_flag("--slurm", args->slurm,
                "Run the stages as Slurm jobs: features and matching as job "
                "arrays, then mapping (README \"Running on a cluster\")");
  cmd->add_option("--slurm-args", args->slurm_args,
                  "Extra sbatch arguments for every job (e.g. \"-p main "
                  "--mem=8G\")");
  cmd->add_option("--shards", args->shards,
                  "--slurm: tasks per job array (features, matching)")
      ->check(CLI::PositiveNumber)
      ->capture_default_str();
  cmd->add_option("--retries", args->retries,
                  "--slurm: times a failed or cancelled task is run again")
      ->check(CLI::NonNegativeNumber)
      ->capture_default_str();
  cmd->add_flag("--no-wait", args->no_wait,
                "--slurm: submit, print the job ids and return (`vantage "
                "status WORKSPACE` follows)");
  // One job of a --slurm run (pipeline/stages/cluster_task.h); not for
  // users, so not in --help.
  cmd->add_option("--cluster-task", args->cluster_task)->group("");
  AddWaitForWorkspaceFlag(cmd);
  cmd->callback([args] { RunReconstruct(*args); });
}

}  // namespace vantage::cli
