// Internal to ba/ceres: the Ceres backend of AdjustBundle (BaBackend::kCeres,
// and LinearSolver::kSparseCholesky, which has no native implementation):
// the layout's problem solved by Ceres' Levenberg-Marquardt and linear
// solvers, with our residuals evaluated by a ReprojectionCache. The
// reference the native backend is compared against.
#pragma once

#include <map>

#include "ba/problem/ba_layout.h"
#include "ba/problem/bundle_adjustment_summary.h"

namespace vantage::internal {

// Fills the solver-dependent fields of `out` (iterations, costs, RMS,
// times, trace, covariance); `solver` is resolved (not kAuto). Leaves the
// solution in the layout's buffers; `hit_min_radius` says whether Ceres
// stopped with lambda at its ceiling (for the diagnosis).
void AdjustBundleCeres(const BundleAdjustmentOptions& options,
                       LinearSolver solver, BaLayout* layout,
                       BundleAdjustmentSummary* out, bool* hit_min_radius,
                       const std::map<Point3DId, PointPrior>* priors = nullptr);

}  // namespace vantage::internal
