// A start for global positioning that follows the view graph: camera
// centres chained along a maximum spanning tree of the pairs (most inliers
// first), one unit along each pair's translation direction.
//
// Why: from GLOMAP's random start, Levenberg-Marquardt on a long chain of
// images (a street, a corridor, a video) unfolds the chain slowly and can
// settle folded (measured on synthetic streets: README "Mappers"); chained
// centres have the chain's shape from the start, off only in the lengths
// of the baselines, which the positioning then corrects.
#pragma once

#include <Eigen/Core>
#include <map>
#include <vector>

#include "pipeline/global/rotation_averaging.h"

namespace vantage {

// `rotations`: world-to-camera, from rotation averaging. Pairs without a
// translation (zero) are not used; an image no used pair reaches is left
// out of the result (the caller starts it elsewhere).
std::map<ImageId, Eigen::Vector3d> SpanningTreeCenters(
    const std::vector<RelativeRotation>& pairs,
    const std::map<ImageId, Eigen::Matrix3d>& rotations);

}  // namespace vantage
