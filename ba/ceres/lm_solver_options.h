// The Levenberg-Marquardt settings every Vantage least-squares problem is
// solved with (bundle adjustment, and the small textbook problems in tests
// that check the maths). The linear solver is chosen separately.
#pragma once

#include <ceres/solver.h>

#include "ba/problem/bundle_adjustment_options.h"

namespace vantage {

ceres::Solver::Options MakeLmSolverOptions(
    const BundleAdjustmentOptions& options);

}  // namespace vantage
