#include "tools/bench/bench_row.h"

namespace vantage::bench {
namespace {

double Ratio(double numerator, double denominator) {
  if (!(denominator > 0) || std::isnan(numerator)) return kNotAvailable;
  return numerator / denominator;
}

}  // namespace

Comparison Compare(const SolverRun& ours, const SolverRun& reference,
                   const SolverRun& reference_sparse_schur,
                   const SolverRun& reference_best) {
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
  if (reference_best.ok) {
    c.wall_ratio_best = Ratio(ours.wall_seconds, reference_best.wall_seconds);
    c.memory_ratio_best =
        Ratio(static_cast<double>(ours.peak_rss_bytes),
              static_cast<double>(reference_best.peak_rss_bytes));
    if (reference_best.final_cost != 0) {
      c.cost_diff_best_percent = 100 *
                                 (ours.final_cost - reference_best.final_cost) /
                                 reference_best.final_cost;
    }
  }
  return c;
}

double SecondsToWithin(const SolverRun& run, double target, double fraction) {
  if (!run.ok || std::isnan(run.solve_seconds)) return kNotAvailable;
  const double overhead = run.wall_seconds - run.solve_seconds;
  const double limit = target * (1 + fraction);
  if (run.initial_cost <= limit) return overhead;
  for (const auto& [seconds, cost] : run.cost_trace) {
    if (cost <= limit) return overhead + seconds;
  }
  return kNotAvailable;
}

double SecondsPerIteration(const SolverRun& run) {
  if (!run.ok || run.iterations <= 0) return kNotAvailable;
  return run.solve_seconds / run.iterations;
}

}  // namespace vantage::bench
