#include "tools/bench/bench_runner.h"

#include <algorithm>
#include <cstdio>
#include <filesystem>
#include <map>
#include <utility>

#include "tools/bench/our_solver.h"
#include "tools/bench/plain_text_cache.h"
#include "tools/bench/reference_solver.h"

namespace vantage::bench {
namespace fs = std::filesystem;
namespace {

constexpr char kSparseSchur[] = "sparse-schur";

// "dir/problem-49-7776-pre.txt.bz2" -> "problem-49-7776-pre".
std::string ProblemLabel(const std::string& path) {
  std::string name = fs::path(path).filename().string();
  for (const char* suffix : {".bz2", ".txt"}) {
    const std::string s = suffix;
    if (name.size() > s.size() &&
        name.compare(name.size() - s.size(), s.size(), s) == 0) {
      name.resize(name.size() - s.size());
    }
  }
  return name;
}

// The run with the median wall time (the slower middle one for an even
// count); a failed run, if any, instead, so failures are never hidden.
SolverRun Median(std::vector<SolverRun> runs) {
  for (const SolverRun& run : runs) {
    if (!run.ok) return run;
  }
  std::sort(runs.begin(), runs.end(), [](const auto& a, const auto& b) {
    return a.wall_seconds < b.wall_seconds;
  });
  return runs[runs.size() / 2];
}

std::string Seconds(double s) {
  char text[32];
  std::snprintf(text, sizeof(text), "%.2f s", s);
  return text;
}

}  // namespace

BenchRunner::BenchRunner(const BenchBaOptions& options, ReferencePlan plan,
                         std::ostream& log)
    : options_(options), plan_(std::move(plan)), log_(log) {
  runs_dir_ = (fs::path(options.work_dir) / "bench-runs").string();
  fs::create_directories(runs_dir_);
}

void BenchRunner::RunProblem(const std::string& problem,
                             std::vector<BenchRow>* rows) {
  const std::string label = ProblemLabel(problem);
  const std::string cache =
      (fs::path(options_.work_dir) / "bench-cache").string();
  const std::string plain = PlainTextProblem(problem, cache);
  std::vector<std::string> reference_solvers = options_.solvers;
  std::vector<std::string> extra;  // run for the reference only
  for (const std::string& s : options_.best_of) {
    if (std::find(reference_solvers.begin(), reference_solvers.end(), s) ==
        reference_solvers.end()) {
      reference_solvers.push_back(s);
      extra.push_back(s);
    }
  }

  std::map<std::string, SolverRun> ours, reference;
  for (const std::string& solver : reference_solvers) {
    const bool run_ours =
        std::find(extra.begin(), extra.end(), solver) == extra.end();
    std::vector<SolverRun> our_repeats, reference_repeats;
    // A side stops repeating at its first failure.
    const auto failed = [](const std::vector<SolverRun>& runs) {
      return !runs.empty() && !runs.back().ok;
    };
    for (int k = 0; k < options_.repeat; ++k) {
      if (!plan_.executable.empty() && !failed(reference_repeats)) {
        reference_repeats.push_back(
            RunOnce(label, solver, kReferenceSide, k, plain));
      }
      if (run_ours && !failed(our_repeats)) {
        our_repeats.push_back(RunOnce(label, solver, kOurSide, k, plain));
      }
    }
    if (!reference_repeats.empty()) {
      reference[solver] = Median(reference_repeats);
    }
    if (!our_repeats.empty()) ours[solver] = Median(our_repeats);
  }

  const SolverRun not_run = FailedRun(plan_.why_not);
  const auto find = [&](const std::string& solver) -> const SolverRun& {
    const auto it = reference.find(solver);
    return it == reference.end() ? not_run : it->second;
  };
  // Ceres' fastest Schur solver, and the best final cost of any run.
  std::string best;
  double best_cost = kNotAvailable;
  for (const auto& [solver, run] : reference) {
    if (!run.ok) continue;
    const bool schur =
        std::find(options_.best_of.begin(), options_.best_of.end(), solver) !=
        options_.best_of.end();
    if (schur &&
        (best.empty() || run.wall_seconds < reference.at(best).wall_seconds)) {
      best = solver;
    }
  }
  for (const auto* side : {&ours, &reference}) {
    for (const auto& [solver, run] : *side) {
      if (run.ok && !(run.final_cost >= best_cost)) best_cost = run.final_cost;
    }
  }
  const size_t first = rows->size();
  for (const std::string& solver : options_.solvers) {
    BenchRow our_row{label, solver, kOurSide, ours[solver], {}, ""};
    our_row.vs_reference =
        Compare(our_row.run, find(solver), find(kSparseSchur),
                best.empty() ? not_run : find(best));
    if (!best.empty()) our_row.note = "best ceres: " + best;
    rows->push_back(our_row);
    if (!plan_.executable.empty()) {
      rows->push_back({label, solver, kReferenceSide, find(solver), {}, ""});
    }
  }
  if (!plan_.executable.empty()) {
    for (const std::string& solver : extra) {
      rows->push_back(
          {label, solver, kReferenceSide, find(solver), {}, "for wall/best"});
    }
  }
  for (size_t r = first; r < rows->size(); ++r) {
    (*rows)[r].seconds_to_1_percent =
        SecondsToWithin((*rows)[r].run, best_cost, 0.01);
  }
}

SolverRun BenchRunner::RunOnce(const std::string& label,
                               const std::string& solver,
                               const std::string& side, int k,
                               const std::string& plain) {
  const std::string prefix =
      (fs::path(runs_dir_) /
       (label + "-" + solver + "-" + side + "-" + std::to_string(k + 1)))
          .string();
  log_ << "bench-ba: " << label << " " << solver << " " << side << " (run "
       << k + 1 << "/" << options_.repeat << ") ... " << std::flush;
  SolverRun run;
  if (side == kReferenceSide) {
    run = RunReference(
        ReferenceCommand(plan_.executable, plain, solver, options_.loss,
                         options_.threads, options_.max_iterations),
        prefix);
  } else {
    run = RunOurs(
        OurCommand(options_.vantage_executable, plain, solver, options_.loss,
                   options_.threads, options_.max_iterations),
        prefix);
  }
  if (run.ok) {
    log_ << Seconds(run.wall_seconds) << " wall, " << run.iterations
         << " iterations\n";
  } else {
    log_ << "FAILED: " << run.error << "\n";
  }
  return run;
}

}  // namespace vantage::bench
