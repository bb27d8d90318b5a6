// Reprojection residual (predicted minus measured pixel) with analytic
// Jacobians for every camera model. Two block layouts:
//  - split:  pose (6), intrinsics (N), point (3) — intrinsics shared by
//            several images or held constant;
//  - merged: pose and intrinsics in one block (6 + N), point (3) — one
//            camera per image, as in BAL; Ceres then uses its specialised
//            Schur eliminator for fixed block sizes (2, 3, 9 for BAL).
#pragma once

#include <ceres/cost_function.h>

#include <Eigen/Core>

#include "ba/problem/rotation_jacobian.h"
#include "pipeline/model/camera_model.h"

namespace vantage {

enum class CostLayout { kSplit, kMerged };

// Residual and Jacobians of one observation, in a cost function's block
// layout as Ceres passes them: `blocks` are (camera, point) when merged and
// (pose, intrinsics, point) when split; `jacobians` is null or holds one
// row-major 2 x block-size array per block, any of them null. Returns false
// if the point is on the camera plane (no projection).
bool EvaluateReprojectionBlocks(CameraModelId model, CostLayout layout,
                                double const* const* blocks,
                                const double* observed, double* residual,
                                double** jacobians);

// The same, with the pose's rotation and left Jacobian already computed
// (AngleAxisRotation of blocks[0]): a caller that evaluates many
// observations per pose computes them once per pose.
bool EvaluateReprojectionBlocks(CameraModelId model, CostLayout layout,
                                const RotationWithJacobian& rotation,
                                double const* const* blocks,
                                const double* observed, double* residual,
                                double** jacobians);

// A new cost function (the caller or the ceres::Problem owns it).
ceres::CostFunction* CreateReprojectionCost(CameraModelId model,
                                            CostLayout layout,
                                            const Eigen::Vector2d& observed);

}  // namespace vantage
