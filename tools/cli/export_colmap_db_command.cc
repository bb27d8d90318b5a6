// `vantage export-colmap-db WORKSPACE -o database.db`: the workspace's
// features and verified matches as COLMAP 3.8's database, for `colmap
// mapper` (pipeline/stages/colmap_database_transfer.h).
#include <iostream>
#include <memory>

#include "pipeline/stages/colmap_database_transfer.h"
#include "tools/cli/commands.h"

namespace vantage::cli {

void RegisterExportColmapDbCommand(CLI::App& app) {
  struct Args {
    ColmapExportOptions options;
    bool quiet = false;
  };
  auto args = std::make_shared<Args>();
  CLI::App* cmd = app.add_subcommand(
      "export-colmap-db",
      "A workspace's cameras, features and verified matches as COLMAP 3.8's "
      "database.db (for colmap mapper)");
  cmd->add_option("WORKSPACE", args->options.workspace,
                  "Workspace folder (with database.db)")
      ->required();
  cmd->add_option("-o,--output", args->options.output,
                  "COLMAP database file to write (new)")
      ->required();
  cmd->add_flag("--overwrite", args->options.overwrite,
                "Replace an existing output file");
  cmd->add_flag("--quiet", args->quiet, "Print nothing (errors aside)");
  cmd->callback([args] {
    const ColmapExportSummary s = ExportColmapDatabase(args->options);
    if (args->quiet) return;
    std::cout << "export-colmap-db: " << s.images << " images, " << s.cameras
              << " cameras, " << s.keypoints << " keypoints, " << s.pairs
              << " pairs (" << s.pairs_verified << " verified) -> "
              << args->options.output << "\n";
  });
}

}  // namespace vantage::cli
