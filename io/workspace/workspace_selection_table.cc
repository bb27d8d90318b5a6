// WorkspaceDatabase's stored pair selection (see the header): the pairs
// `vantage match --select-only` chose, for `vantage match --shard` jobs to
// split. Created on first use, like the retrieval tables.
#include "io/workspace/sqlite_database.h"
#include "io/workspace/workspace_database.h"

namespace vantage {

void WorkspaceDatabase::WriteSelectedPairs(const std::vector<PairId>& pairs,
                                           const std::string& selection_id) {
  db_->Execute(R"sql(
CREATE TABLE IF NOT EXISTS selected_pairs (
  position INTEGER PRIMARY KEY NOT NULL,
  pair_id INTEGER NOT NULL);
)sql");
  SqliteTransaction transaction(db_.get());
  db_->Execute("DELETE FROM selected_pairs");
  SqliteStatement insert = db_->Prepare(
      "INSERT INTO selected_pairs (position, pair_id) VALUES (?, ?)");
  for (size_t i = 0; i < pairs.size(); ++i) {
    insert.BindInt(1, static_cast<int64_t>(i))
        .BindInt(2, static_cast<int64_t>(pairs[i]))
        .Run();
  }
  SqliteStatement meta = db_->Prepare(
      "INSERT OR REPLACE INTO meta (key, value) VALUES ('selection_id', ?)");
  meta.BindText(1, selection_id).Run();
  transaction.Commit();
}

std::vector<PairId> WorkspaceDatabase::ReadSelectedPairs(
    std::string* selection_id) {
  std::vector<PairId> pairs;
  selection_id->clear();
  SqliteStatement exists = db_->Prepare(
      "SELECT count(*) FROM sqlite_master WHERE type = 'table' AND name = "
      "'selected_pairs'");
  exists.Step();
  if (exists.ColumnInt(0) == 0) return pairs;
  *selection_id = ReadMeta("selection_id").value_or("");
  SqliteStatement select =
      db_->Prepare("SELECT pair_id FROM selected_pairs ORDER BY position");
  while (select.Step()) pairs.push_back(select.ColumnInt(0));
  return pairs;
}

}  // namespace vantage
