// One line of the benchmark's results: a problem, a solver, a side (ours or
// the Ceres reference) and, on our rows, how we compare with the reference.
#pragma once

#include <string>

#include "tools/bench/solver_run.h"

namespace vantage::bench {

inline constexpr char kOurSide[] = "ours";
inline constexpr char kReferenceSide[] = "ceres";

// Ours over the reference; NaN where the reference has no number.
struct Comparison {
  double wall_ratio = kNotAvailable;  // process wall time, same solver
  double wall_ratio_sparse_schur = kNotAvailable;  // vs reference sparse-schur
  double solve_ratio = kNotAvailable;  // solver-reported time, same solver
  double final_cost_diff_percent = kNotAvailable;  // (ours - ref) / ref
  // Against Ceres' fastest Schur solver on the problem (by wall time).
  double wall_ratio_best = kNotAvailable;
  double memory_ratio_best = kNotAvailable;  // peak RSS
  double cost_diff_best_percent = kNotAvailable;
};

Comparison Compare(const SolverRun& ours, const SolverRun& reference,
                   const SolverRun& reference_sparse_schur,
                   const SolverRun& reference_best);

struct BenchRow {
  std::string problem;  // file name without ".txt.bz2"
  std::string solver;   // our spelling, e.g. sparse-schur
  std::string side;     // kOurSide or kReferenceSide
  SolverRun run;
  Comparison vs_reference;  // our rows only
  std::string note;         // e.g. why the reference has no numbers
  // Process seconds until the cost is within 1% of the best final cost of
  // any run on the problem: start-up and loading (wall - solve) plus the
  // solver's time at that iteration.
  double seconds_to_1_percent = kNotAvailable;
};

// Seconds to within `fraction` above `target` cost, as above; NaN if the
// trace never gets there.
double SecondsToWithin(const SolverRun& run, double target, double fraction);

// Solve seconds per iteration, NaN if unknown.
double SecondsPerIteration(const SolverRun& run);

}  // namespace vantage::bench
