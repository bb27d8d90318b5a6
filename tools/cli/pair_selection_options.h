// The pair-selection options `match` and `reconstruct` share (one place
// for their names, help and validation).
#pragma once

#include <CLI/CLI.hpp>
#include <string>

#include "pipeline/stages/matching_stage.h"

namespace vantage::cli {

struct PairSelectionArgs {
  std::string matcher = "auto";
  std::string descriptor = "vlad";
};

// --matcher, --overlap, --retrieval-k, --retrieval-descriptor,
// --query-expansion,
// --no-metadata-neighbours, writing into `options` (and `args`).
void AddPairSelectionOptions(CLI::App* cmd, PairSelectionArgs* args,
                             MatchingStageOptions* options);
// Sets options->selection and the retrieval descriptor (with its
// vocabulary) from args; throws InputError for an unknown name.
void ApplyPairSelectionArgs(const PairSelectionArgs& args,
                            MatchingStageOptions* options);

}  // namespace vantage::cli
