// `vantage match -w WORKSPACE`: matches and verifies image pairs of a
// workspace made by `vantage features` (pipeline/stages/matching_stage.h).
#include <iostream>
#include <memory>
#include <string>

#include "pipeline/base/error.h"
#include "pipeline/stages/matching_stage.h"
#include "pipeline/stages/shard_spec.h"
#include "tools/cli/commands.h"
#include "tools/cli/option_parsing.h"
#include "tools/cli/pair_selection_options.h"

namespace vantage::cli {
namespace {

struct MatchArgs {
  MatchingStageOptions stage;
  PairSelectionArgs pairs;
  std::string shard;
  bool quiet = false;
};

void PrintSummary(const MatchingStageSummary& s) {
  std::cout << "match: " << s.pairs_selected << " pairs of " << s.num_images
            << " images (" << ToString(s.selection_used) << "), "
            << s.pairs_tried << " matched, " << s.pairs_skipped
            << " skipped (already matched), in " << FormatDuration(s.seconds)
            << "\n";
  std::cout << "match: " << s.pairs_verified << " pairs verified, "
            << s.total_inliers << " inlier correspondences (of "
            << s.total_matches << " matches)\n";
  std::cout << "match: by type:";
  for (const auto& [type, count] : s.pairs_by_type) {
    std::cout << " " << type << " " << count;
  }
  if (!s.pairs_rejected_by_reason.empty()) {
    std::cout << "\nmatch: rejected because:";
    for (const auto& [why, count] : s.pairs_rejected_by_reason) {
      std::cout << " " << why << " " << count;
    }
  }
  if (!s.pairs_flagged_by_risk.empty()) {
    std::cout << "\nmatch: kept but flagged:";
    for (const auto& [risk, count] : s.pairs_flagged_by_risk) {
      std::cout << " " << risk << " " << count;
    }
  }
  std::cout << "\nmatch: peak memory " << static_cast<int>(s.peak_memory_mb)
            << " MB\n";
}

void RunMatch(MatchArgs& args) {
  ApplyPairSelectionArgs(args.pairs, &args.stage);
  if (!args.shard.empty()) args.stage.shard = ParseShardSpec(args.shard);
  args.stage.progress = args.quiet ? ProgressMode::kQuiet : ProgressMode::kAuto;
  const MatchingStageSummary summary = RunMatchingStage(args.stage, std::cerr);
  if (args.stage.shard || args.stage.select_only) {
    if (!args.quiet) {
      std::cout << "match: " << summary.pairs_selected << " pairs"
                << (args.stage.select_only
                        ? " selected, stored"
                        : " in the shard, " +
                              std::to_string(summary.pairs_tried) + " matched")
                << ", in " << FormatDuration(summary.seconds) << "\n";
    }
    return;
  }
  if (!args.stage.list_pairs_path.empty()) {
    if (!args.quiet) {
      std::cout << "match: " << summary.pairs_selected << " pairs ("
                << ToString(summary.selection_used) << ") written to "
                << args.stage.list_pairs_path << "\n";
    }
    return;
  }
  if (!args.quiet) PrintSummary(summary);
}

}  // namespace

void RegisterMatchCommand(CLI::App& app) {
  auto args = std::make_shared<MatchArgs>();
  MatchingStageOptions& stage = args->stage;
  CLI::App* cmd = app.add_subcommand(
      "match", "Match and verify image pairs of a workspace (resumable)");
  cmd->add_option("-w,--workspace", stage.workspace,
                  "Workspace folder made by `vantage features`")
      ->required();
  AddPairSelectionOptions(cmd, &args->pairs, &stage);
  cmd->add_option("--list-pairs", stage.list_pairs_path,
                  "Write the selected pairs to FILE (\"name1 name2\" "
                  "lines) and match nothing");
  cmd->add_flag("--select-only", stage.select_only,
                "Select the pairs and store those not yet matched for "
                "`--shard` jobs; match nothing");
  cmd->add_option("--shard", args->shard,
                  "I/N: match only the I-th of N blocks of the stored "
                  "selection into WORKSPACE/shards/match-I-of-N, for "
                  "`vantage merge` (the workspace is only read)");
  cmd->add_option("--ratio", stage.match.ratio, "Lowe's ratio test threshold")
      ->capture_default_str();
  cmd->add_option("--min-inliers", stage.verification.min_inliers,
                  "Fewer inliers: the pair is not verified")
      ->capture_default_str();
  cmd->add_option("--seed", stage.verification.seed,
                  "RANSAC seed, mixed with each pair's id")
      ->capture_default_str();
  cmd->add_option("--threads", stage.num_threads, "Pairs matched at once")
      ->capture_default_str();
  cmd->add_flag("--quiet", args->quiet, "Only warnings and errors");
  AddWaitForWorkspaceFlag(cmd);
  cmd->callback([args] { RunMatch(*args); });
}

}  // namespace vantage::cli
