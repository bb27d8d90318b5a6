// Sparse bundle adjustment of a Reconstruction by Levenberg-Marquardt
// (Ceres), with Schur elimination of the points, a robust loss and analytic
// Jacobians. Three parts are kept apart, as in COLMAP: the config says what
// is in the problem, the options say how to solve it, the summary says what
// happened.
#pragma once

#include <map>
#include <set>
#include <string>
#include <vector>

#include "pipeline/model/reconstruction.h"

namespace vantage {

enum class LinearSolver {
  kAuto,            // dense Schur for few cameras, sparse Schur otherwise
  kDenseSchur,      // Schur complement, dense Cholesky of the camera system
  kSparseSchur,     // Schur complement, sparse Cholesky (SuiteSparse)
  kIterativeSchur,  // PCG on the Schur complement, Schur-Jacobi preconditioner
  kSparseCholesky,  // no Schur elimination: sparse normal equations
};

enum class LossType { kHuber, kCauchy, kSquared };

enum class IntrinsicsRefinement {
  kNone,                // intrinsics held constant
  kFocal,               // focal length(s) only
  kFocalAndDistortion,  // focal and radial terms, principal point held
  kAll,                 // every parameter of the model
};

// How the seven-dimensional similarity gauge of a reconstruction is fixed.
enum class GaugeFixing {
  kNone,  // leave it free (BAL problems; LM damping copes with it)
  // Fix the first image's pose and the largest translation coordinate of
  // the second image's pose (rotation, position and scale), as COLMAP does.
  kFirstImageAndScale,
  // Fix the first image's pose only; the scale stays free, which LM's
  // damping handles. Every pose block then keeps its full size, so Ceres
  // can use its fixed-size Schur eliminator (the incremental mapper's
  // intermediate adjustments; covariance needs kFirstImageAndScale).
  kFirstImage,
};

// Which implementation runs the Levenberg-Marquardt loop.
enum class BaBackend {
  kNative,  // ours (ba/native): explicit Schur elimination, 2-thread kernels
  kCeres,   // Ceres' minimizer and linear solvers, our residuals: reference
};

const char* ToString(BaBackend b);
BaBackend ParseBaBackend(const std::string& s);
const char* ToString(LinearSolver s);
const char* ToString(LossType l);
const char* ToString(IntrinsicsRefinement r);
// Parse the CLI spellings ("sparse-schur", "huber", "focal", ...); throw
// InputError naming the value and the accepted ones.
LinearSolver ParseLinearSolver(const std::string& s);
LossType ParseLossType(const std::string& s);
IntrinsicsRefinement ParseIntrinsicsRefinement(const std::string& s);

// What is variable in the problem.
struct BundleAdjustmentConfig {
  std::set<ImageId> constant_poses;     // poses held fixed
  std::set<Point3DId> constant_points;  // points held fixed
  std::set<CameraId> constant_cameras;  // intrinsics held fixed
  // Only these images take part; empty means every registered image.
  std::set<ImageId> images;
  // Only observations of these points take part; empty means all points
  // the chosen images observe (local BA restricts it to the local points).
  std::set<Point3DId> points;
  GaugeFixing gauge = GaugeFixing::kNone;
};

// How to solve it.
struct BundleAdjustmentOptions {
  BaBackend backend = BaBackend::kNative;            // see BaBackend
  LinearSolver linear_solver = LinearSolver::kAuto;  // see LinearSolver
  LossType loss = LossType::kHuber;                  // robust kernel
  double loss_scale = 1.0;  // pixels where the robust kernel bends
  IntrinsicsRefinement refine_intrinsics = IntrinsicsRefinement::kAll;
  int num_threads = 2;               // Ceres threads for evaluation and solve
  int max_iterations = 50;           // LM iterations at most
  double function_tolerance = 1e-6;  // relative cost change to stop at
  double gradient_tolerance = 1e-10;
  double parameter_tolerance = 1e-8;
  bool compute_covariance = false;  // per-image pose standard deviations
  bool print_progress = false;      // per-iteration lines to stdout
  bool diagnose = true;             // run the diagnosis (BaSymptom) at the end
  // kAuto: dense Schur up to this many variable cameras (native: measured
  // crossover with CHOLMOD, see README), sparse Schur above.
  int auto_dense_schur_max_cameras = 50;

  // Empty if valid, else what is wrong.
  std::string Check() const;
};

// Per-image pose uncertainty from sigma^2 (J^T J)^-1 restricted to the pose.
struct PoseUncertainty {
  double position_std = 0;      // sqrt of the largest eigenvalue, world units
  double rotation_std_deg = 0;  // sqrt of the largest eigenvalue, degrees
  Eigen::Vector3d position_axis_std = Eigen::Vector3d::Zero();  // x y z
  // Full covariance of (angle-axis, translation); held coordinates are 0.
  Eigen::Matrix<double, 6, 6> pose_covariance =
      Eigen::Matrix<double, 6, 6>::Zero();
};

// One Levenberg-Marquardt iteration as the diagnosis reads it.
struct BaStep {
  int iteration = 0;
  double cost = 0;  // of the kept state after the iteration
  bool accepted = false;
  bool valid = true;  // the linear solve gave a usable step
  double radius = 0;  // trust region radius after it (lambda = 1 / radius)
  int linear_iterations = 0;
};

// One line of the "what breaks, and how to tell" table (README), measured
// on the run: what was measured against which threshold, and if it fired,
// the likely cause and the fix.
struct BaSymptom {
  std::string name;  // divergence, oscillation, outliers, loss-scale, ...
  bool present = false;
  double value = 0;      // the measure
  double threshold = 0;  // it fires beyond this
  std::string measured;  // the measure in words, with its numbers
  std::string cause;
  std::string fix;
};

struct BundleAdjustmentSummary {
  int iterations = 0;
  int successful_iterations = 0;
  double initial_cost = 0;  // Ceres' cost: half the sum of robustified terms
  double final_cost = 0;
  double initial_rms_px = 0;  // plain reprojection error, before and after
  double final_rms_px = 0;
  std::string termination;    // CONVERGENCE, NO_CONVERGENCE, FAILURE, ...
  std::string linear_solver;  // what was actually used
  bool usable = false;        // a solution was found (converged or not)
  double jacobian_seconds = 0;
  double linear_solver_seconds = 0;
  double residual_seconds = 0;
  double total_seconds = 0;  // solve only
  double setup_seconds = 0;  // building the problem
  double covariance_seconds = 0;
  size_t peak_memory_bytes = 0;  // of the whole process so far
  int num_residuals = 0;
  int num_parameters = 0;
  int num_cameras = 0;
  int num_points = 0;
  double sigma2 = 0;  // estimated observation variance (px^2)
  std::map<ImageId, PoseUncertainty> uncertainty;     // if computed
  std::vector<std::pair<double, double>> cost_trace;  // (seconds, cost)
  std::vector<BaStep> steps;         // every iteration after the 0th
  std::vector<BaSymptom> diagnosis;  // if options.diagnose
  double diagnosis_seconds = 0;
  std::string backend;  // native or ceres
};

// Refines `reconstruction` in place.
BundleAdjustmentSummary AdjustBundle(const BundleAdjustmentConfig& config,
                                     const BundleAdjustmentOptions& options,
                                     Reconstruction* reconstruction);

}  // namespace vantage
