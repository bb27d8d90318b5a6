// `vantage status WORKSPACE`: where a `reconstruct --slurm` run stands
// (tools/cluster/slurm_run.h).
#include <iostream>
#include <memory>
#include <string>

#include "tools/cli/commands.h"
#include "tools/cluster/slurm_run.h"

namespace vantage::cli {

void RegisterStatusCommand(CLI::App& app) {
  auto workspace = std::make_shared<std::string>();
  CLI::App* cmd = app.add_subcommand(
      "status", "Where the workspace's `reconstruct --slurm` run stands");
  cmd->add_option("WORKSPACE", *workspace, "Workspace folder")->required();
  cmd->callback(
      [workspace] { cluster::PrintRunStatus(*workspace, std::cout); });
}

}  // namespace vantage::cli
