// `vantage merge -w WORKSPACE`: folds finished shards (WORKSPACE/shards)
// into the workspace (pipeline/stages/shard_merge.h).
#include <iostream>
#include <memory>
#include <sstream>
#include <string>

#include "pipeline/stages/shard_merge.h"
#include "tools/cli/commands.h"
#include "tools/cli/option_parsing.h"

namespace vantage::cli {

void RegisterMergeCommand(CLI::App& app) {
  auto workspace = std::make_shared<std::string>();
  auto quiet = std::make_shared<bool>(false);
  CLI::App* cmd = app.add_subcommand(
      "merge",
      "Fold the finished shards of `features --shard` and `match --shard` "
      "into the workspace (idempotent)");
  cmd->add_option("-w,--workspace", *workspace, "Workspace folder")->required();
  cmd->add_flag("--quiet", *quiet, "Only errors");
  AddWaitForWorkspaceFlag(cmd);
  cmd->callback([workspace, quiet] {
    std::ostringstream silent;
    const ShardMergeSummary s =
        MergeShards(*workspace, *quiet ? silent : std::cerr);
    if (*quiet) return;
    std::cout << "merge: " << s.images_added << " images and " << s.pairs_added
              << " pairs added from " << s.features_shards << " features and "
              << s.match_shards << " match shards\n";
  });
}

}  // namespace vantage::cli
