// The benchmark's reference: Ceres' own bundle_adjuster example, built from
// the ceres-solver-doc sources into the build folder (nothing is copied into
// the repository) and run as a child process with options matching ours.
#pragma once

#include <optional>
#include <string>
#include <vector>

#include "tools/bench/solver_run.h"

namespace vantage::bench {

struct ReferenceBuild {
  std::string executable;  // set if usable
  std::string error;       // else why not, in one line
  bool rebuilt = false;    // compiled by this call
  double build_seconds = 0;
};

// Builds `out_dir`/bundle_adjuster from bundle_adjuster.cc and bal_problem.cc
// in `examples_dir` with g++ -O3 -DNDEBUG, unless it exists and is newer
// than every source. The compiler's output goes to `out_dir`/build.log.
ReferenceBuild EnsureReferenceBuilt(const std::string& examples_dir,
                                    const std::string& out_dir);

// The example's --linear_solver for our solver spelling ("sparse-schur" ->
// "sparse_schur", "sparse-cholesky" -> "sparse_normal_cholesky", ...), or
// nullopt if it has none.
std::optional<std::string> ReferenceLinearSolver(const std::string& solver);

// Whether the example can use our loss: "huber" (its --robustify is
// HuberLoss(1.0)) or "none"; it has no other.
bool ReferenceSupportsLoss(const std::string& loss);

// The command line for one run. `solver` and `loss` must be supported.
std::vector<std::string> ReferenceCommand(const std::string& executable,
                                          const std::string& plain_problem,
                                          const std::string& solver,
                                          const std::string& loss, int threads,
                                          int max_iterations);

// Runs the reference once (stdout and stderr kept in `work_prefix`.out and
// .err) and reads its report.
SolverRun RunReference(const std::vector<std::string>& command,
                       const std::string& work_prefix);

}  // namespace vantage::bench
