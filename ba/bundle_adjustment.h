// Sparse bundle adjustment of a Reconstruction by Levenberg-Marquardt, with
// Schur elimination of the points, a robust loss and analytic Jacobians.
// The default backend is our own minimizer (ba/native: explicit Schur
// complement, dense / sparse / iterative reduced camera solvers); Ceres'
// minimizer runs the same problem as the reference (BaBackend::kCeres), and
// the whole normal equations without elimination (kSparseCholesky).
// Three parts are kept apart, as in COLMAP: the config says what is in the
// problem, the options say how to solve it (both in
// ba/problem/bundle_adjustment_options.h), the summary says what happened
// (ba/problem/bundle_adjustment_summary.h).
#pragma once

#include "ba/problem/bundle_adjustment_options.h"
#include "ba/problem/bundle_adjustment_summary.h"
#include "pipeline/model/reconstruction.h"

namespace vantage {

// Refines `reconstruction` in place.
BundleAdjustmentSummary AdjustBundle(const BundleAdjustmentConfig& config,
                                     const BundleAdjustmentOptions& options,
                                     Reconstruction* reconstruction);

struct PointsAdjustmentSummary {
  size_t points = 0;        // points with two or more registered views
  size_t observations = 0;  // their observations in registered images
  size_t iterations = 0;    // summed over the points
  double initial_cost = 0;  // half the robust cost, as the BA's summary
  double final_cost = 0;
  double seconds = 0;
};

// Moves the points alone, every registered pose and camera held, to their
// robust least-squares positions (the options' loss and scale, iteration
// limit, tolerances and threads): each point is its own problem of three
// parameters, solved to its own convergence, where AdjustBundle with
// everything else held keeps every point iterating until the slowest has
// converged. Only the points move; the same bits on any thread count.
PointsAdjustmentSummary AdjustPointsAlone(
    const BundleAdjustmentOptions& options, Reconstruction* reconstruction);

}  // namespace vantage
