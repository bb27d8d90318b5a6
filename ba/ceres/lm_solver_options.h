// Ceres' Levenberg-Marquardt settings for a bundle adjustment by the Ceres
// backend (and for the small textbook problems in tests that check the
// maths): the same tolerances and trust-region rule as the native
// minimizer's (ba/native/lm_minimizer.h), one Ceres thread (the residuals
// are evaluated by the ReprojectionCache). The linear solver is chosen
// separately.
#pragma once

#include <ceres/solver.h>

#include "ba/problem/bundle_adjustment_options.h"

namespace vantage {

ceres::Solver::Options MakeLmSolverOptions(
    const BundleAdjustmentOptions& options);

}  // namespace vantage
