#include "tools/bench/bench_row.h"

namespace vantage::bench {
namespace {

double Ratio(double numerator, double denominator) {
  if (!(denominator > 0) || std::isnan(numerator)) return kNotAvailable;
  return numerator / denominator;
}

}  // namespace

Comparison Compare(const SolverRun& ours, const SolverRun& reference,
                   const SolverRun& reference_sparse_schur) {
  Comparison c;
  if (!ours.ok) return c;
  if (reference.ok) {
    c.wall_ratio = Ratio(ours.wall_seconds, reference.wall_seconds);
    c.solve_ratio = Ratio(ours.solve_seconds, reference.solve_seconds);
    if (reference.final_cost != 0) {
      c.final_cost_diff_percent =
          100 * (ours.final_cost - reference.final_cost) / reference.final_cost;
    }
  }
  if (reference_sparse_schur.ok) {
    c.wall_ratio_sparse_schur =
        Ratio(ours.wall_seconds, reference_sparse_schur.wall_seconds);
  }
  return c;
}

double SecondsPerIteration(const SolverRun& run) {
  if (!run.ok || run.iterations <= 0) return kNotAvailable;
  return run.solve_seconds / run.iterations;
}

}  // namespace vantage::bench
