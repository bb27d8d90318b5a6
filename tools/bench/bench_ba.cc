#include "tools/bench/bench_ba.h"

#include <cstdio>
#include <filesystem>
#include <set>

#include "pipeline/base/error.h"
#include "tools/bench/bench_runner.h"
#include "tools/bench/bench_table.h"
#include "tools/bench/child_process.h"
#include "tools/bench/cost_plot.h"
#include "tools/bench/reference_solver.h"

namespace vantage::bench {
namespace fs = std::filesystem;
namespace {

const char* const kKnownSolvers[] = {"dense-schur", "sparse-schur",
                                     "iterative-schur", "sparse-cholesky"};

std::string KnownSolverList() {
  std::string list;
  for (const char* s : kKnownSolvers) {
    list += (list.empty() ? "" : ", ") + std::string(s);
  }
  return list;
}

std::string Seconds(double s) {
  char text[32];
  std::snprintf(text, sizeof(text), "%.2f s", s);
  return text;
}

ReferencePlan PlanReference(const BenchBaOptions& options, std::ostream& log) {
  ReferencePlan plan;
  if (!ReferenceSupportsLoss(options.loss)) {
    plan.why_not =
        "reference: Ceres' bundle_adjuster has only Huber(1.0) (--loss huber) "
        "and no loss (--loss none), not '" +
        options.loss + "'; reference columns are n/a";
    return plan;
  }
  const std::string dir = (fs::path(options.work_dir) / "reference").string();
  const ReferenceBuild build =
      EnsureReferenceBuilt(options.ceres_examples_dir, dir);
  if (!build.error.empty()) {
    plan.why_not = "reference: " + build.error + "; continuing with ours only";
    return plan;
  }
  if (build.rebuilt) {
    log << "bench-ba: built " << build.executable << " in "
        << Seconds(build.build_seconds) << "\n";
  }
  plan.executable = build.executable;
  return plan;
}

// What a child that does nothing measures: the part of every peak-memory
// figure inherited from this process at fork.
double BaselinePeakMiB() {
  const ChildResult child = RunChild({"/bin/true"}, "", "");
  return child.Succeeded() ? child.peak_rss_bytes / 1048576.0 : kNotAvailable;
}

void WriteOutputs(const BenchBaOptions& options,
                  const std::vector<BenchRow>& rows, std::ostream& out,
                  std::ostream& log, BenchBaOutcome* outcome) {
  if (!options.csv_path.empty()) {
    try {
      WriteCsv(rows, options.csv_path);
      log << "bench-ba: wrote " << options.csv_path << "\n";
    } catch (const std::exception& e) {
      out << "bench-ba: CSV not written: " << e.what() << "\n";
      outcome->csv_failed = true;
    }
  }
  if (!options.plot_path.empty()) {
    const std::string traces = TracesCsvPath(options.plot_path);
    std::string why_not;
    try {
      WriteTracesCsv(rows, traces);
      why_not = PlotCostTraces(options.python, options.plot_script, traces,
                               options.plot_path);
    } catch (const std::exception& e) {
      why_not = e.what();
    }
    if (why_not.empty()) {
      log << "bench-ba: wrote " << options.plot_path << " (traces in " << traces
          << ")\n";
    } else {
      out << "bench-ba: plot not written: " << why_not << "\n";
    }
  }
}

}  // namespace

std::string BenchBaOptions::Check() const {
  if (problems.empty()) return "no problem given";
  if (solvers.empty()) return "--solvers is empty";
  std::set<std::string> seen;
  for (const std::string& s : solvers) {
    if (!ReferenceLinearSolver(s)) {
      return "--solvers: unknown solver '" + s +
             "' (accepted: " + KnownSolverList() + ")";
    }
    if (!seen.insert(s).second) return "--solvers: '" + s + "' given twice";
  }
  for (const std::string& s : best_of) {
    if (!ReferenceLinearSolver(s) || s == "sparse-cholesky") {
      return "--best-of: '" + s + "' is not one of Ceres' Schur solvers";
    }
  }
  if (best_of.empty()) return "--best-of is empty";
  if (loss.empty()) return "--loss is empty";
  if (threads < 1) return "--threads must be at least 1";
  if (max_iterations < 1) return "--max-iterations must be at least 1";
  if (repeat < 1) return "--repeat must be at least 1";
  if (vantage_executable.empty()) return "the vantage executable is unknown";
  if (work_dir.empty()) return "the work folder is unknown";
  return "";
}

BenchBaOutcome RunBenchBa(const BenchBaOptions& options, std::ostream& out,
                          std::ostream& log) {
  if (const std::string why = options.Check(); !why.empty()) {
    throw InputError("bench-ba: " + why);
  }
  for (const std::string& problem : options.problems) {
    if (!fs::is_regular_file(problem)) {
      throw InputError(problem + ": no such file");
    }
  }
  const ReferencePlan plan = PlanReference(options, log);
  out << "bench-ba: loss " << options.loss << ", " << options.threads
      << " threads, at most " << options.max_iterations << " iterations, "
      << (options.repeat > 1 ? "median of " + std::to_string(options.repeat) +
                                   " runs by wall time"
                             : std::string("1 run each"))
      << "; .bz2 inputs decompressed beforehand, so no wall time includes "
         "decompression\n";
  if (!plan.why_not.empty()) out << plan.why_not << "\n";
  for (const std::string& line : TableLegend()) out << "  " << line << "\n";
  char baseline[160];
  std::snprintf(baseline, sizeof(baseline),
                "  peak MiB includes what a child inherits at fork: /bin/true "
                "measures %.1f MiB this way\n",
                BaselinePeakMiB());
  out << baseline << std::flush;

  BenchRunner runner(options, plan, log);
  std::vector<BenchRow> rows;
  for (const std::string& problem : options.problems) {
    runner.RunProblem(problem, &rows);
  }

  BenchBaOutcome outcome;
  for (const BenchRow& row : rows) {
    if (row.side != kOurSide) continue;
    ++outcome.our_runs;
    if (!row.run.ok) ++outcome.our_failures;
  }
  out << "\n";
  PrintTable(rows, out);
  out << std::flush;
  WriteOutputs(options, rows, out, log, &outcome);
  return outcome;
}

}  // namespace vantage::bench
