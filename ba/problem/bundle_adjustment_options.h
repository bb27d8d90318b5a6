// What a bundle adjustment is asked to do, kept apart as in COLMAP: the
// config says what is in the problem, the options say how to solve it.
// Every room of ba/ reads these; callers outside ba/ get them through
// ba/bundle_adjustment.h.
#pragma once

#include <map>
#include <set>
#include <string>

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

// A measured position of a 3D point (a ground control point's surveyed
// coordinates): the residual (xyz - X) / sigma, unweighted by the robust
// loss, sits beside the pixel residuals, which count as one unit per
// pixel, so a prior of sigma metres weighs like one pixel of reprojection
// error at sigma metres of position error.
struct PointPrior {
  Eigen::Vector3d xyz = Eigen::Vector3d::Zero();
  double sigma = 1;  // standard deviation of each coordinate, world units
};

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
  // Position priors on points (which must take part). Only the Ceres
  // backend adds these terms: AdjustBundle runs a problem with priors on
  // it, whatever `options.backend` says, and without the diagnosis (whose
  // symptoms assume pixel residuals only). The priors fix the gauge: use
  // GaugeFixing::kNone with three or more non-collinear priors.
  std::map<Point3DId, PointPrior> point_priors;
};

// How to solve it.
// The share of the reduced camera system's blocks that are nonzero from
// which a dense factorisation of S is the faster one: the sparse factor of
// such an S is nearly full, and the dense Cholesky does the same work
// blocked and vectorised where the sparse one goes entry by entry. One
// crossover for the native `auto` solver, the dense covariance path and
// the diagnosis's slow-solve symptom (each states its own measurement).
inline constexpr double kDenseMinBlockFill = 0.30;

struct BundleAdjustmentOptions {
  BaBackend backend = BaBackend::kNative;            // see BaBackend
  LinearSolver linear_solver = LinearSolver::kAuto;  // see LinearSolver
  LossType loss = LossType::kHuber;                  // robust kernel
  double loss_scale = 1.0;  // pixels where the robust kernel bends
  IntrinsicsRefinement refine_intrinsics = IntrinsicsRefinement::kAll;
  // Threads for evaluation and the linear solve (native: its thread pool;
  // Ceres backend: the residual evaluation, Ceres itself runs on one).
  int num_threads = 2;
  int max_iterations = 50;           // LM iterations at most
  double function_tolerance = 1e-6;  // relative cost change to stop at
  double gradient_tolerance = 1e-10;
  double parameter_tolerance = 1e-8;
  bool compute_covariance = false;  // per-image pose standard deviations
  bool print_progress = false;      // per-iteration lines to stdout
  bool diagnose = true;             // run the diagnosis (BaSymptom) at the end
  // kAuto: dense Schur up to this many variable cameras (native: measured
  // crossover with CHOLMOD, see README), sparse Schur above; the native
  // backend also takes dense above it when S is at least 30% full
  // (ba/native/native_bundle_adjustment.cc).
  int auto_dense_schur_max_cameras = 50;

  // Empty if valid, else what is wrong.
  std::string Check() const;
};

}  // namespace vantage
