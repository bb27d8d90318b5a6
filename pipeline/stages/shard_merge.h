// `vantage merge -w WORKSPACE`: folds the finished shards of
// WORKSPACE/shards (shard_spec.h) into the workspace. Features shards go
// in shard order and each shard's images in name order, so images and
// cameras get the ids one machine gives them; match shards add the pair
// results the workspace does not hold. Idempotent: what the workspace
// already holds is skipped, so merging twice, or after a rerun of some
// shards, changes nothing more.
//
// Every shard is checked before anything is written, and the merge is
// refused (InputError naming the shard) for a shard that is not finished
// (running, killed, requeued), a file that is not a readable workspace
// (half-written, corrupt), a shard of another image folder, other
// extraction or matching options, or another stored selection, and for
// features shards that are not one complete set 0..N-1.
#pragma once

#include <ostream>
#include <string>

#include "pipeline/base/progress.h"

namespace vantage {

struct ShardMergeSummary {
  int features_shards = 0;
  int images_added = 0;    // by this merge
  int images_already = 0;  // already in the workspace
  int failed_images_added = 0;
  int match_shards = 0;
  int pairs_added = 0;
  int pairs_already = 0;
  double seconds = 0;
};

ShardMergeSummary MergeShards(const std::string& workspace, std::ostream& log,
                              ProgressMode progress = ProgressMode::kAuto);

}  // namespace vantage
