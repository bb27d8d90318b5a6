#include "tools/bench/reference_solver.h"

#include <filesystem>
#include <map>
#include <sstream>
#include <stdexcept>
#include <system_error>

#include "tools/bench/ceres_report_parser.h"
#include "tools/bench/child_process.h"

namespace vantage::bench {
namespace fs = std::filesystem;
namespace {

constexpr char kExecutableName[] = "bundle_adjuster";
// Compiled together; the headers only decide whether to rebuild.
const char* const kSources[] = {"bundle_adjuster.cc", "bal_problem.cc"};
const char* const kHeaders[] = {"bal_problem.h", "snavely_reprojection_error.h",
                                "random.h"};
// Debian's Eigen headers, which Ceres' headers include.
constexpr char kEigenInclude[] = "-I/usr/include/eigen3";

// True if `target` exists and is newer than every existing input.
bool IsUpToDate(const fs::path& target, const fs::path& examples) {
  std::error_code ec;
  const auto built = fs::last_write_time(target, ec);
  if (ec) return false;
  std::vector<const char*> inputs(std::begin(kSources), std::end(kSources));
  inputs.insert(inputs.end(), std::begin(kHeaders), std::end(kHeaders));
  for (const char* name : inputs) {
    const auto changed = fs::last_write_time(examples / name, ec);
    if (!ec && changed >= built) return false;
  }
  return true;
}

// The compiler's first error, else its last line.
std::string FirstCompilerError(const std::string& log) {
  std::istringstream lines(log);
  for (std::string line; std::getline(lines, line);) {
    if (line.find("error") != std::string::npos) return line.substr(0, 200);
  }
  return LastLine(log);
}

}  // namespace

ReferenceBuild EnsureReferenceBuilt(const std::string& examples_dir,
                                    const std::string& out_dir) {
  ReferenceBuild build;
  const fs::path examples(examples_dir);
  for (const char* name : kSources) {
    if (!fs::is_regular_file(examples / name)) {
      build.error = "Ceres' example " + (examples / name).string() +
                    " not found (package ceres-solver-doc)";
      return build;
    }
  }
  const fs::path target = fs::path(out_dir) / kExecutableName;
  if (IsUpToDate(target, examples)) {
    build.executable = target.string();
    return build;
  }

  std::error_code ec;
  fs::create_directories(out_dir, ec);
  if (ec) {
    build.error = "cannot create " + out_dir + ": " + ec.message();
    return build;
  }
  const std::string temporary = target.string() + ".tmp";
  const std::string log = (fs::path(out_dir) / "build.log").string();
  std::vector<std::string> command = {"g++", "-O3", "-DNDEBUG", "-std=c++17"};
  for (const char* name : kSources) {
    command.push_back((examples / name).string());
  }
  command.insert(command.end(), {kEigenInclude, "-o", temporary, "-lceres",
                                 "-lglog", "-lgflags"});
  const ChildResult compiled = RunChild(command, "", log);
  build.build_seconds = compiled.wall_seconds;
  if (!compiled.Succeeded()) {
    const std::string last = FirstCompilerError(ReadTextFile(log));
    build.error = "cannot build Ceres' bundle_adjuster: " + compiled.error +
                  (last.empty() ? "" : " (" + last + ")") + "; see " + log;
    fs::remove(temporary, ec);
    return build;
  }
  fs::rename(temporary, target, ec);
  if (ec) {
    build.error = "cannot rename " + temporary + ": " + ec.message();
    return build;
  }
  build.executable = target.string();
  build.rebuilt = true;
  return build;
}

std::optional<std::string> ReferenceLinearSolver(const std::string& solver) {
  static const std::map<std::string, std::string> kNames = {
      {"dense-schur", "dense_schur"},
      {"sparse-schur", "sparse_schur"},
      {"iterative-schur", "iterative_schur"},
      {"sparse-cholesky", "sparse_normal_cholesky"}};
  const auto it = kNames.find(solver);
  if (it == kNames.end()) return std::nullopt;
  return it->second;
}

bool ReferenceSupportsLoss(const std::string& loss) {
  return loss == "huber" || loss == "none";
}

std::vector<std::string> ReferenceCommand(const std::string& executable,
                                          const std::string& plain_problem,
                                          const std::string& solver,
                                          const std::string& loss, int threads,
                                          int max_iterations) {
  const std::optional<std::string> ceres_solver = ReferenceLinearSolver(solver);
  if (!ceres_solver || !ReferenceSupportsLoss(loss)) {
    throw std::logic_error("ReferenceCommand: unsupported " + solver + "/" +
                           loss);
  }
  std::vector<std::string> command = {
      executable, "--input=" + plain_problem,
      "--linear_solver=" + *ceres_solver,
      "--num_threads=" + std::to_string(threads),
      "--num_iterations=" + std::to_string(max_iterations)};
  // The example's default preconditioner (jacobi) is not what ours uses.
  if (*ceres_solver == "iterative_schur") {
    command.push_back("--preconditioner=schur_jacobi");
  }
  if (loss == "huber") command.push_back("--robustify");
  return command;
}

SolverRun RunReference(const std::vector<std::string>& command,
                       const std::string& work_prefix) {
  const std::string out = work_prefix + ".out";
  const std::string err = work_prefix + ".err";
  const ChildResult child = RunChild(command, out, err);
  if (!child.Succeeded()) {
    const std::string last = ReasonLine(ReadTextFile(err));
    return FailedRun(child.error + (last.empty() ? "" : ": " + last));
  }
  CeresReport report;
  try {
    report = ParseCeresReport(ReadTextFile(out));
  } catch (const std::runtime_error& e) {
    return FailedRun(std::string(e.what()) + " (in " + out + ")");
  }
  SolverRun run;
  run.ok = true;
  run.iterations = report.iterations;
  run.initial_cost = report.initial_cost;
  run.final_cost = report.final_cost;
  run.solve_seconds = report.total_seconds;
  run.jacobian_seconds = report.jacobian_seconds;
  run.linear_solver_seconds = report.linear_solver_seconds;
  run.wall_seconds = child.wall_seconds;
  run.peak_rss_bytes = child.peak_rss_bytes;
  run.termination = report.termination;
  run.linear_solver = report.linear_solver;
  run.cost_trace = AcceptedCostTrace(report);
  return run;
}

}  // namespace vantage::bench
