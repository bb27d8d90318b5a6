#include "pipeline/stages/model_export.h"

#include <filesystem>

#include "io/models/colmap_model.h"
#include "io/ply/camera_frusta.h"
#include "io/ply/ply_io.h"
#include "pipeline/base/error.h"

namespace vantage {

void ExportModel(const Reconstruction& reconstruction, const std::string& dir,
                 bool with_scene_ply) {
  std::error_code ec;
  std::filesystem::create_directories(dir + "/sparse", ec);
  if (ec) throw IoError(dir + ": cannot create folder: " + ec.message());
  WritePly(CloudFromReconstruction(reconstruction), dir + "/points.ply");
  const double size = DefaultFrustumSize(reconstruction);
  WriteCameraFrustaPly(reconstruction, size, dir + "/cameras.ply");
  if (with_scene_ply) {
    WritePointsAndCamerasPly(reconstruction, size, dir + "/scene.ply");
  }
  WriteColmapText(reconstruction, dir + "/sparse");
}

}  // namespace vantage
