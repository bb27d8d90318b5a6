// `vantage import-colmap-db database.db -w WORKSPACE`: COLMAP's (or hloc's)
// features and verified matches as a new workspace for `vantage map`
// (pipeline/stages/colmap_database_transfer.h).
#include <iostream>
#include <memory>

#include "pipeline/stages/colmap_database_transfer.h"
#include "tools/cli/commands.h"

namespace vantage::cli {

void RegisterImportColmapDbCommand(CLI::App& app) {
  struct Args {
    ColmapImportOptions options;
    bool quiet = false;
  };
  auto args = std::make_shared<Args>();
  CLI::App* cmd = app.add_subcommand(
      "import-colmap-db",
      "COLMAP's (or hloc's) database.db as a new workspace: `vantage map "
      "IMAGES -w WORKSPACE -o OUT` then maps its verified matches");
  cmd->add_option("DATABASE", args->options.database,
                  "COLMAP 3.8 database file")
      ->required();
  cmd->add_option("-w,--workspace", args->options.workspace,
                  "Workspace folder to make (new)")
      ->required();
  cmd->add_option("--images", args->options.image_dir,
                  "The photos' folder: keypoints take their colours from it "
                  "(COLMAP's database holds none)");
  cmd->add_flag("--overwrite", args->options.overwrite,
                "Replace an existing workspace folder");
  cmd->add_flag("--quiet", args->quiet, "Print nothing (errors aside)");
  cmd->callback([args] {
    const ColmapImportSummary s = ImportColmapDatabase(args->options);
    if (args->quiet) return;
    std::cout << "import-colmap-db: " << s.images << " images, " << s.cameras
              << " cameras, " << s.keypoints << " keypoints ("
              << s.images_with_descriptors << " images with descriptors), "
              << s.pairs << " pairs (" << s.pairs_verified << " verified, "
              << s.inliers << " inliers) -> " << args->options.workspace
              << "\n";
  });
}

}  // namespace vantage::cli
