#include "ba/ceres/lm_solver_options.h"

#include "ba/ceres/reprojection_cache.h"

namespace vantage {

ceres::Solver::Options MakeLmSolverOptions(
    const BundleAdjustmentOptions& options) {
  ceres::Solver::Options s;
  s.minimizer_type = ceres::TRUST_REGION;
  s.trust_region_strategy_type = ceres::LEVENBERG_MARQUARDT;
  s.max_num_iterations = options.max_iterations;
  // options.num_threads evaluate the residuals (ReprojectionCache).
  s.num_threads = internal::kCeresThreads;
  s.function_tolerance = options.function_tolerance;
  s.gradient_tolerance = options.gradient_tolerance;
  s.parameter_tolerance = options.parameter_tolerance;
  s.minimizer_progress_to_stdout = options.print_progress;
  s.logging_type =
      options.print_progress ? ceres::PER_MINIMIZER_ITERATION : ceres::SILENT;
  return s;
}

}  // namespace vantage
