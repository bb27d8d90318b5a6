#include "tools/inspect/inspect_input.h"

#include <filesystem>
#include <fstream>
#include <sstream>

#include "io/models/colmap_model.h"
#include "pipeline/base/error.h"

namespace vantage {
namespace {

namespace fs = std::filesystem;

nlohmann::json ReadReport(const std::string& path) {
  std::ifstream in(path, std::ios::binary);
  if (!in) throw InputError(path + ": cannot open");
  std::ostringstream text;
  text << in.rdbuf();
  nlohmann::json report =
      nlohmann::json::parse(text.str(), nullptr, /*allow_exceptions=*/false);
  if (report.is_discarded() || !report.is_object()) {
    throw InputError(path + ": not a JSON object (a broken report.json?)");
  }
  return report;
}

}  // namespace

InspectInput LoadInspectInput(const std::string& path) {
  InspectInput input;
  input.path = path;
  std::error_code ec;
  if (!fs::exists(path, ec)) {
    throw InputError(path + ": no such file or folder");
  }
  if (!fs::is_directory(path, ec)) {
    input.cloud = ReadPly(path);
    return input;
  }
  input.model_dir = FindColmapTextModel(path);
  if (input.model_dir.empty()) {
    // A folder with only a cloud in it is still worth a look.
    const fs::path ply = fs::path(path) / "points.ply";
    if (fs::exists(ply, ec)) {
      input.cloud = ReadPly(ply.string());
      return input;
    }
    throw InputError(path +
                     ": no COLMAP text model (cameras.txt, images.txt, "
                     "points3D.txt) in it, in sparse/ or in sparse/0/, and "
                     "no points.ply");
  }
  input.model = ReadColmapText(input.model_dir);
  if (input.model->points().empty()) {
    throw InputError(input.model_dir + ": the model has no 3D points");
  }
  input.cloud = CloudFromReconstruction(*input.model);
  // Ours sits next to sparse/; a bare COLMAP model has none.
  for (const fs::path& candidate :
       {fs::path(path) / "report.json",
        fs::path(input.model_dir) / "report.json"}) {
    if (fs::exists(candidate, ec)) {
      input.report_path = candidate.string();
      input.report = ReadReport(input.report_path);
      break;
    }
  }
  return input;
}

}  // namespace vantage
