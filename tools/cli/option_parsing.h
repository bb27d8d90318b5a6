// Parsing of option values shared by several subcommands.
#pragma once

#include <CLI/CLI.hpp>
#include <array>
#include <string>

#include "pipeline/model/camera_model.h"

namespace vantage::cli {

// "fx,fy,cx,cy" -> four numbers; throws InputError naming the option.
std::array<double, 4> ParseIntrinsics(const std::string& text);
// "PINHOLE" / "SIMPLE_RADIAL" / "RADIAL"; throws InputError.
CameraModelId ParseImageCameraModel(const std::string& text);

// --masks DIR on a subcommand that extracts features (`features`,
// `reconstruct`): COLMAP's mask convention (io/images/image_mask.h).
void AddMasksOption(CLI::App* command, std::string* mask_dir);

// --wait on a subcommand that opens a workspace: wait for another process
// using it to finish instead of stopping at once
// (io/workspace/workspace_lock.h).
void AddWaitForWorkspaceFlag(CLI::App* command);

}  // namespace vantage::cli
