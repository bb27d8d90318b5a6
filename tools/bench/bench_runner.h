// The measurements of one problem: for every solver, the reference and ours
// in turn, `repeat` times each, keeping the median run; plus the reference's
// sparse-schur for the wall/ref-ss column when it is not in the list.
#pragma once

#include <ostream>
#include <string>
#include <vector>

#include "tools/bench/bench_ba.h"
#include "tools/bench/bench_row.h"

namespace vantage::bench {

// Whether the reference runs, decided once per benchmark.
struct ReferencePlan {
  std::string executable;  // empty if the reference does not run
  std::string why_not;     // then: one line saying why
};

class BenchRunner {
 public:
  // Run files (stdout, stderr of every child) go to work_dir/bench-runs/,
  // plain-text copies of .bz2 problems to work_dir/bench-cache/.
  BenchRunner(const BenchBaOptions& options, ReferencePlan plan,
              std::ostream& log);

  // Appends the problem's rows: per solver ours, then the reference's.
  void RunProblem(const std::string& problem, std::vector<BenchRow>* rows);

 private:
  SolverRun RunOnce(const std::string& label, const std::string& solver,
                    const std::string& side, int k, const std::string& plain);

  const BenchBaOptions& options_;
  const ReferencePlan plan_;
  std::ostream& log_;
  std::string runs_dir_;
};

}  // namespace vantage::bench
