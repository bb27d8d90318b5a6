#include "tools/inspect/inspect_input.h"

#include <cstdio>
#include <filesystem>
#include <fstream>
#include <sstream>

#include "io/models/colmap_model.h"
#include "pipeline/base/error.h"

namespace vantage {
namespace {

namespace fs = std::filesystem;

InspectInput LoadInspectFiles(const std::string& path);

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

// "PREFIX REST" -> REST for the first comment starting with PREFIX.
std::string CommentValue(const std::vector<std::string>& comments,
                         const std::string& prefix) {
  for (const std::string& c : comments) {
    if (c.rfind(prefix + " ", 0) == 0) return c.substr(prefix.size() + 1);
  }
  return "";
}

// The frame a georeference.json states for the ENU files beside it.
bool FrameFromGeoreference(const fs::path& folder, InspectInput* input) {
  std::error_code ec;
  const fs::path file = folder / "georeference.json";
  if (!fs::exists(file, ec)) return false;
  const nlohmann::json g = ReadReport(file.string());
  const nlohmann::json& o = g["frame"]["origin"];
  char text[256];
  std::snprintf(text, sizeof(text),
                "local east-north-up (x east, y north, z up), origin "
                "%.7f N %.7f E %.2f m (WGS84, ellipsoidal); projected copy "
                "%s in %s (%s)",
                o.value("latitude_deg", 0.0), o.value("longitude_deg", 0.0),
                o.value("height_m", 0.0),
                g["projected"].value("points", "").c_str(),
                g["projected"].value("crs", "").c_str(),
                g["projected"].value("name", "").c_str());
  input->frame = text;
  input->units = g["frame"].value("units", "metre");
  return true;
}

void DescribeFrame(InspectInput* input) {
  const std::string crs = CommentValue(input->cloud.comments, "crs");
  if (!crs.empty()) {
    input->frame = crs;
    const std::string units = CommentValue(input->cloud.comments, "units");
    input->units = units.empty() ? "not stated" : units;
    return;
  }
  const fs::path path(input->path);
  std::error_code ec;
  const fs::path folder =
      fs::is_directory(path, ec) ? path : path.parent_path();
  if (FrameFromGeoreference(folder, input)) return;
  if (input->report) {
    input->frame =
        "the mapper's own (not georeferenced: origin, orientation and scale "
        "arbitrary; reconstruct --georeference gps or --gcp for metres)";
    input->units = "arbitrary";
  } else {
    input->frame = "not stated in the file";
    input->units = "not stated";
  }
}

}  // namespace

InspectInput LoadInspectInput(const std::string& path) {
  InspectInput input = LoadInspectFiles(path);
  DescribeFrame(&input);
  return input;
}

namespace {

InspectInput LoadInspectFiles(const std::string& path) {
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

}  // namespace
}  // namespace vantage
