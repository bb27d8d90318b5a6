// Shards of a stage (`vantage features --shard I/N`, `vantage match
// --shard I/N`): shard I of N takes the I-th of N contiguous blocks of the
// stage's work (images in name order, stored pairs in selection order),
// so each shard is a pure function of its inputs, and writes its own
// workspace, WORKSPACE/shards/STAGE-I-of-N/database.db: no two processes
// ever write one SQLite file. A shard is marked finished only when all its
// work is stored; `vantage merge` (shard_merge.h) folds finished ones into
// the workspace. Blocks are contiguous so that folding them in shard order
// gives images and cameras the ids the one-machine run gives them.
#pragma once

#include <cstddef>
#include <string>
#include <utility>

namespace vantage {

class WorkspaceDatabase;

struct ShardSpec {
  int index = 0;  // 0 .. count - 1 (Slurm's $SLURM_ARRAY_TASK_ID)
  int count = 1;
};

// "I/N" with 0 <= I < N; throws InputError naming the text otherwise.
ShardSpec ParseShardSpec(const std::string& text);

// [begin, end) of shard `spec` among `n` items: the blocks differ in size
// by at most one and cover 0 .. n - 1 in order.
std::pair<size_t, size_t> ShardBlock(size_t n, const ShardSpec& spec);

// WORKSPACE/shards/STAGE-I-of-N.
std::string ShardFolder(const std::string& workspace, const std::string& stage,
                        const ShardSpec& spec);
// The stage and spec of a folder named as ShardFolder names them
// ("features-3-of-8"); false for any other name.
bool ParseShardFolderName(const std::string& name, std::string* stage,
                          ShardSpec* spec);

// The shard's identity in its own meta table: the stage, I and N, and what
// it was cut from (`source`: the image folder for features, the stored
// selection's id for matching). Marks it unfinished, and removes its
// report.json, which the stage writes again at its end.
void BeginShard(WorkspaceDatabase& shard, const std::string& stage,
                const ShardSpec& spec, const std::string& source);
// Marks it finished: everything its block asked for is stored.
void FinishShard(WorkspaceDatabase& shard);

}  // namespace vantage
