// `vantage bench-mapper --images N`: a mapper timed on a synthetic scene
// with known truth and no image processing (tools/bench-large runs it at
// 300, 1,000 and 3,000 images for both mappers): the input is what the
// workspace would hold (keypoints, verified inliers with a share of wrong
// matches, relative poses), the output one key=value line.
#include <filesystem>
#include <iomanip>
#include <iostream>
#include <memory>
#include <optional>
#include <sstream>
#include <string>

#include "datasets/ground_truth.h"
#include "datasets/synthetic_mapper_input.h"
#include "io/models/colmap_model.h"
#include "io/workspace/colmap_database.h"
#include "pipeline/base/error.h"
#include "pipeline/base/huge_pages.h"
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
  std::string colmap_reference;  // folder to write COLMAP's input to
};

// The input as COLMAP 3.8's database would hold it after matching
// (DIR/database.db: keypoints, the verified inliers as matches and
// two-view geometries), the truth as Strecha camera files (DIR/gt) and an
// empty DIR/images: `colmap mapper` then maps the same correspondences
// and `vantage evaluate` scores its model against the same truth as ours
// (written to DIR/vantage as COLMAP text once mapped; tools/bench-large
// with the synthetic and colmap parts).
void WriteColmapReference(const SyntheticMapperData& data,
                          const std::string& dir) {
  namespace fs = std::filesystem;
  fs::create_directories(fs::path(dir) / "gt");
  fs::create_directories(fs::path(dir) / "images");
  ColmapDatabaseWriter db((fs::path(dir) / "database.db").string(),
                          /*overwrite=*/true);
  for (const auto& [id, camera] : data.input.cameras) {
    db.WriteCamera(camera, FocalLengthTrusted(data.input, id));
  }
  for (const MapperImage& image : data.input.images) {
    db.WriteImage({image.image_id, image.name, image.camera_id});
    db.WriteKeypoints(image.image_id, image.keypoints);
    const Camera& camera = data.input.cameras.at(image.camera_id);
    GroundTruthCamera gt;
    gt.pose = data.truth.at(image.name);
    gt.K = CalibrationMatrix(camera.model, camera.params.data());
    gt.width = camera.width;
    gt.height = camera.height;
    WriteStrechaCamera(
        gt, (fs::path(dir) / "gt" / (image.name + ".camera")).string());
  }
  for (const MapperPair& pair : data.input.pairs) {
    db.WriteMatches(PairIdFromImageIds(pair.image_id1, pair.image_id2),
                    pair.geometry.inlier_matches);
    // The synthetic pairs carry no homography to convert.
    db.WriteTwoViewGeometry(
        ColmapTwoViewGeometryOf(pair.image_id1, pair.image_id2, pair.geometry));
  }
  db.Commit();
}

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
  if (!args.colmap_reference.empty()) {
    WriteColmapReference(data, args.colmap_reference);
  }

  GlobalMapperOptions global;
  global.threads = args.threads;
  options.ba_threads = args.threads;
  MapperCallbacks callbacks;
  callbacks.on_note = [](const std::string& text) {
    std::cerr << text << "\n";
  };
  // As `vantage reconstruct` maps: without huge pages.
  const ScopedNoHugePages no_huge_pages;
  const Stopwatch mapping;
  const MapperResult result =
      RunMapper(data.input, *choice, options, global, callbacks);
  const double mapping_seconds = mapping.Seconds();
  if (!args.colmap_reference.empty() && !result.models.empty()) {
    WriteColmapText(
        result.models[0].reconstruction,
        (std::filesystem::path(args.colmap_reference) / "vantage").string());
  }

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
  cmd->add_option("--colmap-reference", args->colmap_reference,
                  "Also write the input for COLMAP's mapper to this folder "
                  "(database.db, the truth as Strecha files in gt/, an "
                  "empty images/) and the model as COLMAP text (vantage/)");
  cmd->callback([args] { RunBenchMapper(*args); });
}

}  // namespace vantage::cli
