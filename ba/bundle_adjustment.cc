// AdjustBundle: lays the problem out once, picks the linear solver, hands
// the layout to a backend (ba/native or ba/ceres), diagnoses the solution
// and writes it back.
#include "ba/bundle_adjustment.h"

#include "ba/ba_diagnosis.h"
#include "ba/ceres/ceres_bundle_adjustment.h"
#include "ba/native/native_bundle_adjustment.h"
#include "ba/problem/ba_layout.h"
#include "pipeline/base/error.h"
#include "pipeline/base/process_memory.h"
#include "pipeline/base/stopwatch.h"

namespace vantage {

namespace {

LinearSolver ResolveSolver(LinearSolver requested, int variable_cameras,
                           const BundleAdjustmentOptions& options) {
  if (requested != LinearSolver::kAuto) return requested;
  return variable_cameras <= options.auto_dense_schur_max_cameras
             ? LinearSolver::kDenseSchur
             : LinearSolver::kSparseSchur;
}

// Our minimizer; the diagnosis reads its state at the solution.
void AdjustBundleNative(const BundleAdjustmentOptions& options,
                        LinearSolver solver, internal::BaLayout* layout,
                        BundleAdjustmentSummary* out) {
  internal::NativeBundleAdjustment native(options, solver, layout);
  native.Solve(out);
  solver = native.solver();
  out->linear_solver = ToString(solver);
  if (!options.diagnose || !out->usable) return;
  const Stopwatch start;
  native.system().ComputeGradient(native.pool());
  out->diagnosis = internal::DiagnoseBundle(
      *layout, native.problem(), native.system(), native.pool(),
      internal::MakeDiagnosisInput(options, solver, *out,
                                   native.hit_min_radius()));
  out->diagnosis_seconds = start.Seconds();
}

// Ceres' minimizer; the diagnosis evaluates the Jacobians at its solution.
void AdjustBundleCeres(const BundleAdjustmentOptions& options,
                       LinearSolver solver, internal::BaLayout* layout,
                       BundleAdjustmentSummary* out,
                       const std::map<Point3DId, PointPrior>& priors) {
  bool hit_min_radius = false;
  internal::AdjustBundleCeres(options, solver, layout, out, &hit_min_radius,
                              &priors);
  if (!options.diagnose || !out->usable || !priors.empty()) return;
  const Stopwatch start;
  out->diagnosis =
      internal::DiagnoseSolution(options, solver, *out, hit_min_radius, layout);
  out->diagnosis_seconds = start.Seconds();
}

}  // namespace

BundleAdjustmentSummary AdjustBundle(const BundleAdjustmentConfig& config,
                                     const BundleAdjustmentOptions& options,
                                     Reconstruction* reconstruction) {
  const std::string problem = options.Check();
  if (!problem.empty()) throw InputError("bundle adjustment: " + problem);

  BundleAdjustmentSummary out;
  const Stopwatch setup_start;
  internal::BaLayout layout(config, options, reconstruction);
  out.num_residuals = 2 * layout.num_observations();
  out.num_cameras = static_cast<int>(layout.pose_blocks().size());
  out.num_points = static_cast<int>(layout.point_blocks().size());
  out.num_parameters = static_cast<int>(3 * layout.point_blocks().size() +
                                        layout.num_camera_values());
  out.setup_seconds = setup_start.Seconds();
  if (layout.num_observations() == 0) {
    out.termination = "NO_OBSERVATIONS";
    out.peak_memory_bytes = PeakMemoryBytes();
    return out;
  }

  const LinearSolver solver = ResolveSolver(
      options.linear_solver, layout.num_variable_pose_blocks(), options);
  out.linear_solver = ToString(solver);
  // Sparse Cholesky of the whole system has no native implementation (the
  // point of the native solver is the Schur elimination): Ceres runs it.
  // Point priors (the ground control points of a georeferenced model)
  // are terms our Schur elimination does not carry: Ceres runs those too.
  const bool native = options.backend == BaBackend::kNative &&
                      solver != LinearSolver::kSparseCholesky &&
                      config.point_priors.empty();
  out.backend = native ? "native" : "ceres";
  if (native) {
    // Above the camera count, ours picks dense or sparse by S's fill once
    // its pattern is known (native_bundle_adjustment.cc).
    const bool by_fill = options.linear_solver == LinearSolver::kAuto &&
                         solver == LinearSolver::kSparseSchur;
    AdjustBundleNative(options, by_fill ? LinearSolver::kAuto : solver, &layout,
                       &out);
  } else {
    AdjustBundleCeres(options, solver, &layout, &out, config.point_priors);
  }
  layout.CopyBack();
  out.peak_memory_bytes = PeakMemoryBytes();
  return out;
}

}  // namespace vantage
