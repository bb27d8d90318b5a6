#include "io/models/colmap_model_folder.h"

#include <filesystem>
#include <system_error>

#include "io/models/colmap_model.h"
#include "pipeline/base/error.h"

namespace vantage {

std::string RequireColmapTextModel(const std::string& dir) {
  std::error_code ec;
  if (!std::filesystem::is_directory(dir, ec)) {
    throw InputError(dir + ": not a folder");
  }
  const std::string model = FindColmapTextModel(dir);
  if (model.empty()) {
    throw InputError(dir +
                     ": no COLMAP text model (cameras.txt, images.txt, "
                     "points3D.txt) in it, in sparse/ or in sparse/0/");
  }
  return model;
}

}  // namespace vantage
