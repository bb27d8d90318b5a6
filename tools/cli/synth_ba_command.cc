// `vantage synth-ba`: writes a synthetic BAL problem (and optionally its
// truth) so that BA can be benchmarked at any size without downloads.
#include <filesystem>
#include <iomanip>
#include <iostream>
#include <memory>
#include <sstream>
#include <string>

#include "datasets/synthetic_scene.h"
#include "io/models/bal_io.h"
#include "pipeline/base/error.h"
#include "tools/cli/commands.h"

namespace vantage::cli {
namespace {

struct SynthBaArgs {
  SyntheticSceneOptions scene;
  std::string output;
  std::string truth;
};

// Fails before the (possibly long) synthesis rather than after it.
void CheckWritable(const std::string& path, const char* what) {
  const std::filesystem::path parent =
      std::filesystem::path(path).parent_path();
  if (!parent.empty() && !std::filesystem::is_directory(parent)) {
    throw InputError(std::string(what) + " " + path + ": folder " +
                     parent.string() + " does not exist");
  }
}

void RunSynthBa(const SynthBaArgs& args) {
  const std::string problem = args.scene.Check();
  if (!problem.empty()) throw InputError("synth-ba: " + problem);
  if (!args.truth.empty() && args.truth == args.output) {
    throw InputError("synth-ba: --truth and -o name the same file " +
                     args.output);
  }
  CheckWritable(args.output, "synth-ba: -o");
  if (!args.truth.empty()) CheckWritable(args.truth, "synth-ba: --truth");

  const SyntheticScene scene = SynthesizeScene(args.scene);
  WriteBal(scene.initial, args.output);
  if (!args.truth.empty()) WriteBal(scene.truth, args.truth);

  // key=value so that scripts (tools/bench-ba-scaling) can pick fields out.
  const size_t observations = scene.initial.NumObservations();
  std::ostringstream line;
  line << "synth-ba: cameras=" << scene.initial.images().size()
       << " points=" << scene.initial.points().size()
       << " observations=" << observations
       << " mean_track_length=" << std::fixed << std::setprecision(2)
       << static_cast<double>(observations) / scene.initial.points().size()
       << " path=" << args.output;
  if (!args.truth.empty()) line << " truth=" << args.truth;
  std::cout << line.str() << "\n";
}

}  // namespace

void RegisterSynthBaCommand(CLI::App& app) {
  auto args = std::make_shared<SynthBaArgs>();
  SyntheticSceneOptions& scene = args->scene;
  scene.model = CameraModelId::kBal;
  // Defaults for benchmarking: noisy pixels and an initial state several
  // pixels off (0.01 rad is ~8 px at f = 800), so that BA has real work.
  scene.noise_px = 0.5;
  scene.pose_perturbation = 1e-2;
  scene.point_perturbation = 5e-2;

  CLI::App* cmd = app.add_subcommand(
      "synth-ba", "Write a synthetic BAL problem with known truth");
  cmd->add_option("--cameras", scene.num_cameras, "Number of cameras (>= 2)")
      ->required();
  cmd->add_option("--points", scene.num_points, "Number of 3D points")
      ->required();
  cmd->add_option("--noise", scene.noise_px, "Pixel noise sigma")
      ->capture_default_str();
  cmd->add_option("--outliers", scene.outlier_fraction,
                  "Fraction of observations made gross outliers")
      ->capture_default_str();
  cmd->add_option("--pose-perturbation", scene.pose_perturbation,
                  "Sigma added to each angle-axis and translation parameter")
      ->capture_default_str();
  cmd->add_option("--point-perturbation", scene.point_perturbation,
                  "Sigma added to each point coordinate, world units")
      ->capture_default_str();
  cmd->add_option("--seed", scene.seed, "Random seed")->capture_default_str();
  cmd->add_option("-o,--output", args->output,
                  "Output BAL file (initial state; .bz2 compresses)")
      ->required();
  cmd->add_option("--truth", args->truth,
                  "Also write the exact scene to this BAL file");
  cmd->callback([args] { RunSynthBa(*args); });
}

}  // namespace vantage::cli
