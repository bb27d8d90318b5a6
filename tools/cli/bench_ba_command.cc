// `vantage bench-ba PROBLEM...`: our bundle adjustment against Ceres' own
// bundle_adjuster example, in the same run. The work is in tools/bench/.
#include <filesystem>
#include <iostream>
#include <memory>
#include <stdexcept>
#include <string>

#include "tools/bench/bench_ba.h"
#include "tools/cli/commands.h"

#ifndef VANTAGE_CERES_EXAMPLES
#error "VANTAGE_CERES_EXAMPLES must name Ceres' examples folder"
#endif
#ifndef VANTAGE_SOURCE_DIR
#error "VANTAGE_SOURCE_DIR must name the source folder"
#endif

namespace vantage::cli {
namespace {

// The folder of this executable (vantage-full): the `vantage` launcher,
// the reference and the caches live there.
std::filesystem::path OwnFolder() {
  return std::filesystem::read_symlink("/proc/self/exe").parent_path();
}

void RunBenchBaCommand(const bench::BenchBaOptions& parsed) {
  bench::BenchBaOptions options = parsed;
  const std::filesystem::path folder = OwnFolder();
  // Ours runs the way users run it: through the launcher, so with huge
  // pages and from the light vantage-ba.
  options.vantage_executable = (folder / "vantage").string();
  options.work_dir = folder.string();
  options.ceres_examples_dir = VANTAGE_CERES_EXAMPLES;
  // Installed (cmake --install), the plot script sits in share/vantage
  // beside bin/; in a build tree it is read from the sources.
  const std::filesystem::path installed =
      folder.parent_path() / "share/vantage/plot_cost_time.py";
  options.plot_script =
      std::filesystem::exists(installed)
          ? installed.string()
          : std::string(VANTAGE_SOURCE_DIR) + "/tools/plot_cost_time.py";
  const bench::BenchBaOutcome outcome =
      bench::RunBenchBa(options, std::cout, std::cerr);
  if (outcome.our_failures > 0) {
    throw std::runtime_error(std::to_string(outcome.our_failures) + " of " +
                             std::to_string(outcome.our_runs) +
                             " runs of `vantage ba` failed (see the table)");
  }
  if (outcome.csv_failed) throw std::runtime_error("the CSV was not written");
}

}  // namespace

void RegisterBenchBaCommand(CLI::App& app) {
  auto options = std::make_shared<bench::BenchBaOptions>();
  CLI::App* sub = app.add_subcommand(
      "bench-ba",
      "Benchmark `vantage ba` against Ceres' bundle_adjuster example (built "
      "once next to this executable) on the same problems and settings");
  sub->add_option("PROBLEM", options->problems,
                  "BAL problems (plain text or .bz2)")
      ->required()
      ->check(CLI::ExistingFile);
  sub->add_option("--threads", options->threads, "Threads for both solvers")
      ->capture_default_str()
      ->check(CLI::PositiveNumber);
  sub->add_option("--solvers", options->solvers,
                  "Comma-separated: dense-schur, sparse-schur, "
                  "iterative-schur, sparse-cholesky")
      ->delimiter(',')
      ->capture_default_str();
  sub->add_option("--best-of", options->best_of,
                  "Ceres' Schur solvers whose fastest each of ours is "
                  "compared with (wall/best)")
      ->delimiter(',')
      ->capture_default_str();
  sub->add_option("--loss", options->loss,
                  "Robust loss for ours; the reference has huber (1.0) and "
                  "none only")
      ->capture_default_str();
  sub->add_option("--max-iterations", options->max_iterations,
                  "Iteration limit for both solvers")
      ->capture_default_str()
      ->check(CLI::PositiveNumber);
  sub->add_option("--csv", options->csv_path, "Also write the rows as CSV");
  sub->add_option("--plot", options->plot_path,
                  "Also plot cost against time to this PNG (traces CSV "
                  "written next to it; needs python3-matplotlib)");
  sub->add_option("--repeat", options->repeat,
                  "Runs per measurement; the median by wall time is shown")
      ->capture_default_str()
      ->check(CLI::PositiveNumber);
  sub->callback([options] { RunBenchBaCommand(*options); });
}

}  // namespace vantage::cli
