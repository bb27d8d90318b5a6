// `vantage bench-mapper --images N`: a mapper timed on a synthetic scene
// with known truth and no image processing (tools/bench-large runs it at
// 300, 1,000 and 3,000 images for both mappers): the input is what the
// workspace would hold (keypoints, verified inliers with a share of wrong
// matches, relative poses), the output one key=value line.
#include <iomanip>
#include <iostream>
#include <memory>
#include <optional>
#include <sstream>
#include <string>

#include "datasets/synthetic_mapper_input.h"
#include "pipeline/base/error.h"
#include "pipeline/base/process_memory.h"
#include "pipeline/base/stopwatch.h"
#include "pipeline/sfm/mapper_choice.h"
#include "pipeline/sfm/relative_rotations.h"
#include "tools/cli/commands.h"

namespace vantage::cli {
namespace {

struct BenchMapperArgs {
  int images = 300;
  int points_per_image = 150;
  double noise_px = 0.5;
  double wrong_matches = 0.02;
  std::string mapper = "global";
  uint32_t seed = 1;
  int threads = 2;
};

void RunBenchMapper(const BenchMapperArgs& args) {
  const std::optional<MapperChoice> choice = ParseMapperChoice(args.mapper);
  if (!choice || *choice == MapperChoice::kAuto) {
    throw InputError("bench-mapper: --mapper: expected incremental or global");
  }
  SyntheticSceneOptions scene;
  scene.num_cameras = args.images;
  scene.num_points = args.images * args.points_per_image;
  scene.model = CameraModelId::kPinhole;
  scene.noise_px = args.noise_px;
  scene.mean_track_length = 5;
  scene.seed = args.seed;
  if (std::string why = scene.Check(); !why.empty()) {
    throw InputError("bench-mapper: " + why);
  }
  const Stopwatch setup;
  SyntheticMapperData data =
      MakeSyntheticMapperInput(scene, args.wrong_matches, args.seed);
  MapperOptions options;
  options.seed = static_cast<int>(args.seed);
  // What verification would have left in the workspace: relative poses.
  EstimateMissingRelativePoses(&data.input, options.init_max_error_px,
                               args.threads, args.seed);
  const double setup_seconds = setup.Seconds();

  GlobalMapperOptions global;
  global.threads = args.threads;
  options.ba_threads = args.threads;
  MapperCallbacks callbacks;
  callbacks.on_note = [](const std::string& text) {
    std::cerr << text << "\n";
  };
  const Stopwatch mapping;
  const MapperResult result =
      RunMapper(data.input, *choice, options, global, callbacks);
  const double mapping_seconds = mapping.Seconds();

  std::ostringstream line;
  line << std::setprecision(6) << "bench-mapper: mapper=" << args.mapper
       << " images=" << data.input.images.size()
       << " pairs=" << data.input.pairs.size()
       << " models=" << result.models.size();
  if (!result.models.empty()) {
    const Reconstruction& rec = result.models[0].reconstruction;
    line << " registered=" << rec.NumRegisteredImages()
         << " points=" << rec.points().size()
         << " rms_reprojection_px=" << rec.RmsReprojectionError();
    if (const auto eval =
            EvaluatePoses(RegisteredPosesByName(rec), data.truth)) {
      line << " median_rotation_deg=" << eval->median_rotation_deg
           << " max_rotation_deg=" << eval->max_rotation_deg
           << " median_position_pct="
           << 100 * eval->median_position / eval->scene_extent;
    }
  } else {
    line << " registered=0";
  }
  line << " setup_seconds=" << setup_seconds
       << " mapping_seconds=" << mapping_seconds
       << " seconds_per_image=" << mapping_seconds / data.input.images.size()
       << " peak_memory_mb=" << PeakMemoryBytes() / (1024.0 * 1024.0);
  std::cout << line.str() << "\n";
}

}  // namespace

void RegisterBenchMapperCommand(CLI::App& app) {
  auto args = std::make_shared<BenchMapperArgs>();
  CLI::App* cmd = app.add_subcommand(
      "bench-mapper",
      "Time a mapper on a synthetic scene with known truth (no images)");
  cmd->add_option("--images", args->images, "Images (cameras) in the scene")
      ->capture_default_str();
  cmd->add_option("--points-per-image", args->points_per_image,
                  "3D points per image")
      ->capture_default_str();
  cmd->add_option("--noise", args->noise_px, "Pixel noise sigma")
      ->capture_default_str();
  cmd->add_option("--wrong-matches", args->wrong_matches,
                  "Share of wrong matches added to each pair's inliers")
      ->capture_default_str();
  cmd->add_option("--mapper", args->mapper, "incremental or global")
      ->capture_default_str();
  cmd->add_option("--seed", args->seed, "Random seed")->capture_default_str();
  cmd->add_option("--threads", args->threads,
                  "Threads (relative poses of the setup, bundle adjustment)")
      ->capture_default_str();
  cmd->callback([args] { RunBenchMapper(*args); });
}

}  // namespace vantage::cli
