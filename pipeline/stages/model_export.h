// Writes one model into a folder: points.ply (coloured points), cameras.ply
// (frusta), optionally scene.ply (both), and sparse/ in COLMAP's text
// format, each file through a temporary name.
#pragma once

#include <string>

#include "pipeline/model/reconstruction.h"

namespace vantage {

void ExportModel(const Reconstruction& reconstruction, const std::string& dir,
                 bool with_scene_ply);

}  // namespace vantage
