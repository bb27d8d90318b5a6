#include "pipeline/stages/shard_spec.h"

#include <cstdio>
#include <filesystem>

#include "io/workspace/workspace_database.h"
#include "pipeline/base/error.h"

namespace vantage {

ShardSpec ParseShardSpec(const std::string& text) {
  ShardSpec spec;
  char tail = 0;
  if (std::sscanf(text.c_str(), "%d/%d%c", &spec.index, &spec.count, &tail) !=
          2 ||
      spec.count < 1 || spec.index < 0 || spec.index >= spec.count) {
    throw InputError("--shard '" + text +
                     "': expected I/N with 0 <= I < N (e.g. 0/8, or "
                     "$SLURM_ARRAY_TASK_ID/8)");
  }
  return spec;
}

std::pair<size_t, size_t> ShardBlock(size_t n, const ShardSpec& spec) {
  const auto count = static_cast<size_t>(spec.count);
  const auto index = static_cast<size_t>(spec.index);
  return {n * index / count, n * (index + 1) / count};
}

std::string ShardFolder(const std::string& workspace, const std::string& stage,
                        const ShardSpec& spec) {
  return (std::filesystem::path(workspace) / "shards" /
          (stage + "-" + std::to_string(spec.index) + "-of-" +
           std::to_string(spec.count)))
      .string();
}

bool ParseShardFolderName(const std::string& name, std::string* stage,
                          ShardSpec* spec) {
  char word[16] = {0};
  char tail = 0;
  if (std::sscanf(name.c_str(), "%15[a-z]-%d-of-%d%c", word, &spec->index,
                  &spec->count, &tail) != 3 ||
      spec->count < 1 || spec->index < 0 || spec->index >= spec->count) {
    return false;
  }
  *stage = word;
  return true;
}

void BeginShard(WorkspaceDatabase& shard, const std::string& stage,
                const ShardSpec& spec, const std::string& source) {
  shard.WriteMeta("shard_finished", "false");
  // The shard's report is written at its end: while it is missing the
  // shard has not finished (what `vantage status` reads without opening
  // a database a job may be writing).
  std::error_code error;
  std::filesystem::remove(std::filesystem::path(shard.folder()) / "report.json",
                          error);
  shard.WriteMeta("shard_stage", stage);
  shard.WriteMeta("shard_index", std::to_string(spec.index));
  shard.WriteMeta("shard_count", std::to_string(spec.count));
  shard.WriteMeta("shard_source", source);
}

void FinishShard(WorkspaceDatabase& shard) {
  shard.WriteMeta("shard_finished", "true");
}

}  // namespace vantage
