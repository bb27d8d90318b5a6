// Parsing of option values shared by several subcommands.
#pragma once

#include <array>
#include <string>

#include "pipeline/model/camera_model.h"

namespace vantage::cli {

// "fx,fy,cx,cy" -> four numbers; throws InputError naming the option.
std::array<double, 4> ParseIntrinsics(const std::string& text);
// "PINHOLE" / "SIMPLE_RADIAL" / "RADIAL"; throws InputError.
CameraModelId ParseImageCameraModel(const std::string& text);

}  // namespace vantage::cli
