// `vantage export MODEL_DIR -o FILE`: the points and camera frusta of a
// reconstruction as glb, gltf, obj, ply or stl, written by assimp
// (io/export/scene_export.h).
#include <filesystem>
#include <iostream>
#include <memory>

#include "io/export/scene_export.h"
#include "io/models/colmap_model.h"
#include "io/models/colmap_model_folder.h"
#include "io/ply/ply_io.h"
#include "pipeline/base/error.h"
#include "tools/cli/commands.h"
#include "tools/render/scene_frame.h"

namespace vantage::cli {
namespace {

namespace fs = std::filesystem;

struct ExportArgs {
  std::string model_dir;
  std::string output;
  std::string format;  // default: the output's extension
  std::string axes = "upright";
  double frustum_size = 0;
  bool quiet = false;
};

std::string FormatNames() {
  std::string names;
  for (const SceneFormatInfo& info : SceneFormats()) {
    names += (names.empty() ? "" : "|") + std::string(info.name);
  }
  return names;
}

SceneFormat ChosenFormat(const ExportArgs& args) {
  const std::string name =
      !args.format.empty()
          ? args.format
          : fs::path(args.output)
                .extension()
                .string()
                .substr(fs::path(args.output).has_extension() ? 1 : 0);
  if (const auto format = SceneFormatFromName(name)) return *format;
  throw InputError((args.format.empty()
                        ? args.output + ": cannot tell the format from "
                                        "the extension"
                        : "--format: '" + args.format + "' is not known") +
                   "; expected " + FormatNames());
}

void RunExport(const ExportArgs& args) {
  SceneExportOptions options;
  options.format = ChosenFormat(args);
  options.frustum_size = args.frustum_size;
  const std::string dir = RequireColmapTextModel(args.model_dir);
  const Reconstruction model = ReadColmapText(dir);
  if (args.axes == "upright") {
    // The same up and viewing direction as the PNG render and the viewer.
    const SceneFrame frame =
        ComputeSceneFrame(CloudFromReconstruction(model), &model);
    options.axes = UprightAxes(frame.up, frame.forward);
  } else if (args.axes != "model") {
    throw InputError("--axes: expected upright or model, got '" + args.axes +
                     "'");
  }
  if (!(args.frustum_size >= 0)) {
    throw InputError("--frustum-size: must be 0 (automatic) or more");
  }
  const SceneExportSummary s = ExportScene(model, args.output, options);
  if (args.quiet) return;
  const SceneFormatInfo& info = FormatInfo(options.format);
  std::cout << "export: " << s.points << " points, " << s.cameras
            << " camera frusta as " << info.name << " (assimp)";
  if (!info.points && !model.points().empty()) {
    std::cout << "; the " << model.points().size()
              << " points are left out: " << info.name << " holds none";
  }
  std::cout << "\n";
  for (const std::string& file : s.files) {
    std::cout << "export: wrote " << file << "\n";
  }
}

}  // namespace

void RegisterExportCommand(CLI::App& app) {
  auto args = std::make_shared<ExportArgs>();
  CLI::App* cmd = app.add_subcommand(
      "export",
      "Points and camera frusta as glb, gltf, obj, ply or stl (assimp)");
  cmd->add_option("MODEL_DIR", args->model_dir,
                  "Reconstruction output folder (with sparse/) or a COLMAP "
                  "text model")
      ->required();
  cmd->add_option("-o,--output", args->output, "File to write")->required();
  cmd->add_option("--format", args->format,
                  FormatNames() + " (default: from the file's extension)");
  cmd->add_option("--axes", args->axes,
                  "upright: +Y up and the cameras looking down -Z (glTF's "
                  "convention); model: the model's own axes")
      ->capture_default_str();
  cmd->add_option("--frustum-size", args->frustum_size,
                  "Depth of the camera frusta in model units (0: 5% of the "
                  "scene)")
      ->capture_default_str();
  cmd->add_flag("--quiet", args->quiet, "Print nothing (errors aside)");
  cmd->callback([args] { RunExport(*args); });
}

}  // namespace vantage::cli
