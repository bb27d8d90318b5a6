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

}  // namespace vantage
