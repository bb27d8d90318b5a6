// Internal to ba/: one point adjusted with everything else held (with
// nothing else free, the joint problem separates into one per point). Each
// point runs its own Levenberg-Marquardt to its own convergence; the joint
// solver's single trust region kept every point iterating until the
// slowest had converged. AdjustPointsAlone (ba/bundle_adjustment.h) runs it
// for every point of a reconstruction.
#pragma once

#include <Eigen/Core>
#include <vector>

#include "ba/native/robust_loss.h"
#include "ba/problem/bundle_adjustment_options.h"
#include "ba/problem/reprojection_cost.h"
#include "ba/problem/rotation_jacobian.h"

namespace vantage::internal {

// One observation of the point, in the split layout's terms.
struct PointObservation {
  CameraModelId model;
  const double* pose;                    // angle-axis and translation (6)
  const RotationWithJacobian* rotation;  // of the pose, computed once
  const double* camera;                  // the camera's parameters
  Eigen::Vector2d xy;                    // the measured pixel
};

struct PointRefinement {
  int iterations = 0;
  double initial_cost = 0;  // half the robust cost, as the BA's summary
  double final_cost = 0;
};

// Moves `x` to the robust least-squares position of its observations with
// the options' iteration limit and tolerances.
PointRefinement RefinePoint(const std::vector<PointObservation>& observations,
                            const BundleAdjustmentOptions& options,
                            const RobustLoss& loss, Eigen::Vector3d* x);

}  // namespace vantage::internal
