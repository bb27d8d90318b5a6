// What a bundle adjustment reports: the summary both backends fill, the
// per-image pose uncertainty, the iteration record and the diagnosis rows.
// Callers outside ba/ get these through ba/bundle_adjustment.h.
#pragma once

#include <Eigen/Core>
#include <map>
#include <string>
#include <utility>
#include <vector>

#include "pipeline/model/reconstruction.h"

namespace vantage {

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

}  // namespace vantage
