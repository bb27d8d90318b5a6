// A model seen through undistorted cameras: what goes into the sparse/
// folder of an undistorted workspace.
#pragma once

#include <map>

#include "pipeline/model/reconstruction.h"

namespace vantage {

// `model` with each camera replaced by its PINHOLE camera from `pinholes`
// (by camera id; every camera of the model must be there), every 2D
// feature moved to where that camera sees the same ray, and 3D points,
// tracks and poses kept. Each point's error is recomputed in the new
// cameras' pixels.
Reconstruction UndistortModel(const Reconstruction& model,
                              const std::map<CameraId, Camera>& pinholes);

}  // namespace vantage
