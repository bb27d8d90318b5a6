// Internal to ba/: the null space of S when no pose is held. Reprojection
// residuals do not change when the whole model moves by a similarity
// (rotation, translation, scale), so those seven directions, expressed in
// S's columns, span S's null space: the free gauge.
#pragma once

#include <Eigen/Core>

#include "ba/problem/ba_layout.h"

namespace vantage::internal {

struct CovarianceColumns;

// An orthonormal basis (columns.size x 7) of the infinitesimal similarities
// of the model in S's column coordinates: intrinsics do not move; a pose
// (angle-axis w, translation t; x_cam = R X + t) under X -> (1 + s)(I +
// [a]x) X + d moves by dw = -J_l(w)^-1 R a, dt = s t - R d. Requires every
// pose block to be fully variable (the free gauge).
Eigen::MatrixXd GaugeNullSpace(const BaLayout& layout,
                               const CovarianceColumns& columns);

}  // namespace vantage::internal
