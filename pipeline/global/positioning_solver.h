// The native solver behind PositionCamerasAndPoints: Levenberg-Marquardt
// with the scales and points eliminated (see the .cc).
#pragma once

#include <vector>

#include "pipeline/global/global_positioning.h"

namespace vantage {

// Solves from the given start in place (one centre per camera, one point
// per track, one scale per ray); fills the result's iteration count,
// costs, usability and stopping reason.
void SolvePositioning(const std::vector<PositioningObservation>& rays,
                      const std::vector<CameraDirection>& camera_directions,
                      const GlobalPositioningOptions& options,
                      std::vector<Eigen::Vector3d>* centers,
                      std::vector<Eigen::Vector3d>* points,
                      std::vector<double>* scales,
                      GlobalPositioningResult* result);

}  // namespace vantage
