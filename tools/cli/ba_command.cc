// `vantage ba PROBLEM`: bundle-adjusts a BAL problem and prints the summary.
#include <iostream>

#include "ba/bundle_adjustment.h"
#include "io/models/bal_io.h"
#include "io/ply/ply_io.h"
#include "pipeline/base/error.h"
#include "pipeline/base/stopwatch.h"
#include "tools/cli/ba_report.h"
#include "tools/cli/commands.h"

namespace vantage::cli {

namespace {

struct BaArgs {
  std::string problem;
  std::string backend = "native";
  std::string solver =
      "auto";  // dense Schur for few cameras or a full S, else sparse
  std::string loss = "huber";
  std::string refine = "all";
  double loss_scale = 1.0;
  int threads = 2;
  int max_iterations = 50;
  double function_tolerance = 1e-6;
  std::string output;
  std::string ply;
  bool json = false;
  bool covariance = false;
  bool progress = false;
};

void RunBa(const BaArgs& args) {
  BundleAdjustmentOptions options;
  options.backend = ParseBaBackend(args.backend);
  options.linear_solver = ParseLinearSolver(args.solver);
  options.loss = ParseLossType(args.loss);
  options.refine_intrinsics = ParseIntrinsicsRefinement(args.refine);
  options.loss_scale = args.loss_scale;
  options.num_threads = args.threads;
  options.max_iterations = args.max_iterations;
  options.function_tolerance = args.function_tolerance;
  options.compute_covariance = args.covariance;
  options.print_progress = args.progress && !args.json;
  if (const std::string why = options.Check(); !why.empty()) {
    throw InputError(why);
  }

  const Stopwatch load_time;
  Reconstruction reconstruction = ReadBal(args.problem);
  const double load_seconds = load_time.Seconds();

  const BundleAdjustmentSummary summary =
      AdjustBundle(BundleAdjustmentConfig{}, options, &reconstruction);
  if (!args.output.empty()) WriteBal(reconstruction, args.output);
  if (!args.ply.empty()) {
    WritePly(CloudFromReconstruction(reconstruction), args.ply);
  }

  if (args.json) {
    nlohmann::json j = BaSummaryToJson(summary);
    j["problem"] = args.problem;
    j["loss"] = args.loss;
    j["loss_scale_px"] = args.loss_scale;
    j["threads"] = args.threads;
    j["max_iterations"] = args.max_iterations;
    j["time"]["load_s"] = load_seconds;
    std::cout << j.dump() << "\n";
  } else {
    std::cout << args.problem << " (loaded in " << load_seconds << " s)\n";
    PrintBaSummary(summary, std::cout);
  }
  if (!summary.usable) {
    throw std::runtime_error("bundle adjustment failed: " +
                             summary.termination);
  }
}

}  // namespace

void RegisterBaCommand(CLI::App& app) {
  auto args = std::make_shared<BaArgs>();
  CLI::App* cmd = app.add_subcommand(
      "ba", "Bundle-adjust a BAL problem (plain text or .bz2)");
  cmd->add_option("PROBLEM", args->problem, "BAL problem file")->required();
  cmd->add_option("--backend", args->backend,
                  "native (ours) or ceres (Ceres' minimizer, the reference)")
      ->capture_default_str();
  cmd->add_option("--solver", args->solver,
                  "dense-schur|sparse-schur|iterative-schur|sparse-cholesky|"
                  "auto")
      ->capture_default_str();
  cmd->add_option("--loss", args->loss, "huber|cauchy|none")
      ->capture_default_str();
  cmd->add_option("--loss-scale", args->loss_scale,
                  "where the robust loss bends, in pixels")
      ->capture_default_str();
  cmd->add_option("--refine-intrinsics", args->refine,
                  "none|focal|focal-distortion|all")
      ->capture_default_str();
  cmd->add_option("--threads", args->threads, "solver threads")
      ->capture_default_str();
  cmd->add_option("--max-iterations", args->max_iterations,
                  "Levenberg-Marquardt iterations at most")
      ->capture_default_str();
  cmd->add_option("--function-tolerance", args->function_tolerance,
                  "stop when the relative cost decrease is below this")
      ->capture_default_str();
  cmd->add_option("--output", args->output, "write the solved problem (BAL)");
  cmd->add_option("--ply", args->ply, "write the solved points as PLY");
  cmd->add_flag("--json", args->json, "print the summary as JSON");
  cmd->add_flag("--covariance", args->covariance,
                "estimate per-camera pose standard deviations");
  cmd->add_flag("--progress", args->progress, "print every LM iteration");
  cmd->callback([args] { RunBa(*args); });
}

}  // namespace vantage::cli
