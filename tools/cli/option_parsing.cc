#include "tools/cli/option_parsing.h"

#include <iostream>
#include <sstream>

#include "io/workspace/workspace_lock.h"
#include "pipeline/base/error.h"

namespace vantage::cli {

std::array<double, 4> ParseIntrinsics(const std::string& text) {
  std::array<double, 4> k{};
  std::istringstream in(text);
  bool ok = true;
  for (int i = 0; i < 4 && ok; ++i) {
    in >> k[i];
    ok = !in.fail() && k[i] > -1e300;
    if (ok && i < 3) {
      char comma = 0;
      in >> comma;
      ok = comma == ',';
    }
  }
  ok = ok && (in >> std::ws).eof() && k[0] > 0 && k[1] > 0;
  if (!ok) {
    throw InputError(
        "--intrinsics: expected four numbers fx,fy,cx,cy with positive focal "
        "lengths, got '" +
        text + "'");
  }
  return k;
}

CameraModelId ParseImageCameraModel(const std::string& text) {
  const std::optional<CameraModelId> model = ModelFromName(text);
  if (!model || *model == CameraModelId::kBal) {
    throw InputError("--camera-model: unknown model '" + text +
                     "' (PINHOLE, SIMPLE_RADIAL or RADIAL)");
  }
  return *model;
}

void AddMasksOption(CLI::App* command, std::string* mask_dir) {
  command->add_option(
      "--masks", *mask_dir,
      "Folder of masks, as COLMAP: the mask of image NAME (its path in "
      "IMAGES_DIR) is DIR/NAME.png, of the image's size; no features where "
      "it is zero; an image without one is used whole (README \"Masks\")");
}

void AddWaitForWorkspaceFlag(CLI::App* command) {
  command->add_flag_callback(
      "--wait", [] { SetWaitForBusyWorkspaces(true, &std::cerr); },
      "If another vantage is using the workspace, wait for it to finish "
      "(default: stop at once, saying which process has it)");
}

}  // namespace vantage::cli
