// `vantage undistort MODEL_DIR IMAGES_DIR -o OUT`: an undistorted COLMAP
// workspace (images/ and sparse/0/ with PINHOLE cameras) for dense MVS and
// Gaussian-splatting trainers (pipeline/undistort/undistort_workspace.h).
#include <cstdio>
#include <iostream>
#include <memory>

#include "pipeline/base/error.h"
#include "pipeline/undistort/undistort_workspace.h"
#include "tools/cli/commands.h"

namespace vantage::cli {
namespace {

struct UndistortArgs {
  UndistortWorkspaceOptions options;
  std::string format = "txt";
  bool crop = false;
  bool quiet = false;
};

void RunUndistort(UndistortArgs& args) {
  UndistortWorkspaceOptions& o = args.options;
  if (args.format == "txt") {
    o.format = ColmapModelFormat::kText;
  } else if (args.format == "bin") {
    o.format = ColmapModelFormat::kBinary;
  } else {
    throw InputError("--format: expected txt or bin, got '" + args.format +
                     "'");
  }
  // COLMAP's blank_pixels: 0 keeps only valid pixels, 1 the whole frame.
  o.camera.blank_pixels = args.crop ? 0.0 : 1.0;
  o.progress = args.quiet ? ProgressMode::kQuiet : ProgressMode::kAuto;
  const UndistortSummary s = UndistortWorkspace(o, std::cerr);
  if (args.quiet) return;
  std::printf("undistort: %zu images, %zu points, %s model in %s\n", s.images,
              s.points, args.format == "bin" ? "binary" : "text",
              s.model_dir.c_str());
  for (const auto& [id, c] : s.cameras) {
    std::printf(
        "undistort: camera %u PINHOLE %d x %d, fx %.6f fy %.6f cx %.6f cy "
        "%.6f\n",
        id, c.width, c.height, c.params[0], c.params[1], c.params[2],
        c.params[3]);
  }
  std::printf(
      "undistort: mean reprojection error %.4f px before, %.4f px after\n",
      s.mean_error_before_px, s.mean_error_after_px);
}

}  // namespace

void RegisterUndistortCommand(CLI::App& app) {
  auto args = std::make_shared<UndistortArgs>();
  UndistortWorkspaceOptions& o = args->options;
  CLI::App* cmd = app.add_subcommand(
      "undistort",
      "Undistorted images and a PINHOLE COLMAP model for dense MVS and "
      "Gaussian splatting");
  cmd->add_option("MODEL_DIR", o.model_dir,
                  "Reconstruction output folder (with sparse/) or a COLMAP "
                  "text model")
      ->required();
  cmd->add_option("IMAGES_DIR", o.image_dir, "The photos of the model")
      ->required();
  cmd->add_option("-o,--output", o.output_dir,
                  "Workspace to write (images/, sparse/0/)")
      ->required();
  cmd->add_option("--format", args->format, "Model files: txt or bin")
      ->capture_default_str();
  cmd->add_option("--max-image-size", o.camera.max_image_size,
                  "Longest side of the undistorted images, px (0: as "
                  "undistorted)")
      ->capture_default_str();
  cmd->add_flag("--crop", args->crop,
                "Keep only pixels that have a source (COLMAP's "
                "--blank_pixels 0); default: the whole frame, black where "
                "distortion leaves no source (--blank_pixels 1)");
  cmd->add_option("--threads", o.num_threads,
                  "Images undistorted at once (default: all cores)");
  cmd->add_flag("--overwrite", o.overwrite, "Replace an existing OUT");
  cmd->add_flag("--quiet", args->quiet, "Print nothing (errors aside)");
  cmd->callback([args] { RunUndistort(*args); });
}

}  // namespace vantage::cli
