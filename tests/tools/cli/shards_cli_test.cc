// Stages split into shards (`features --shard`, `match --select-only`,
// `match --shard`, `merge`) on the embedded sample: the merged workspace
// holds exactly what one machine stores, rows for rows, and gives the
// same model; merging is idempotent; a shard that is unfinished, corrupt,
// of another folder, of other options or of an older selection is refused
// by name, with nothing written.
#include <gtest/gtest.h>
#include <sqlite3.h>

#include <filesystem>
#include <fstream>
#include <map>
#include <string>
#include <vector>

#include "tests/support/vantage_cli.h"

namespace vantage {
namespace {

namespace fs = std::filesystem;

const std::string kImages =
    std::string(VANTAGE_SOURCE_DIR) + "/datasets/sample/fountain-P11/images";

// Every table's rows, as text, ordered; without what differs by nature
// between two runs (when an image was extracted) and the sharded run's
// own bookkeeping (its stored selection).
std::map<std::string, std::vector<std::string>> Contents(const fs::path& db) {
  sqlite3* handle = nullptr;
  EXPECT_EQ(sqlite3_open_v2(db.c_str(), &handle, SQLITE_OPEN_READONLY, nullptr),
            SQLITE_OK);
  std::map<std::string, std::vector<std::string>> tables;
  std::vector<std::string> names;
  sqlite3_stmt* list = nullptr;
  sqlite3_prepare_v2(handle,
                     "SELECT name FROM sqlite_master WHERE type = 'table'", -1,
                     &list, nullptr);
  while (sqlite3_step(list) == SQLITE_ROW) {
    names.emplace_back(
        reinterpret_cast<const char*>(sqlite3_column_text(list, 0)));
  }
  sqlite3_finalize(list);
  for (const std::string& table : names) {
    if (table == "selected_pairs") continue;
    sqlite3_stmt* rows = nullptr;
    const std::string sql = "SELECT * FROM " + table;
    sqlite3_prepare_v2(handle, sql.c_str(), -1, &rows, nullptr);
    std::vector<std::string>& out = tables[table];
    while (sqlite3_step(rows) == SQLITE_ROW) {
      std::string row;
      for (int c = 0; c < sqlite3_column_count(rows); ++c) {
        const std::string column = sqlite3_column_name(rows, c);
        if (table == "images" && column == "extracted_at") continue;
        if (table == "meta" && c == 0 &&
            std::string(reinterpret_cast<const char*>(
                sqlite3_column_text(rows, 0))) == "selection_id") {
          row = "";
          break;
        }
        const void* blob = sqlite3_column_blob(rows, c);
        row += column + "=" +
               std::string(static_cast<const char*>(blob ? blob : ""),
                           sqlite3_column_bytes(rows, c)) +
               "|";
      }
      if (!row.empty()) out.push_back(row);
    }
    sqlite3_finalize(rows);
    std::sort(out.begin(), out.end());
  }
  sqlite3_close(handle);
  return tables;
}

testing::CommandRun RunQuiet(const std::string& args) {
  return testing::RunVantage(args + " --quiet");
}

void ExpectOk(const testing::CommandRun& run) {
  EXPECT_EQ(run.exit_code, 0) << run.output;
}

// Features in three shards, matching in two, merged after each.
void ShardedWorkspace(const fs::path& ws) {
  for (int i = 0; i < 3; ++i) {
    ExpectOk(RunQuiet("features " + kImages + " -w " + ws.string() +
                      " --shard " + std::to_string(i) + "/3"));
  }
  ExpectOk(RunQuiet("merge -w " + ws.string()));
  ExpectOk(RunQuiet("match -w " + ws.string() + " --select-only"));
  for (int i = 0; i < 2; ++i) {
    ExpectOk(RunQuiet("match -w " + ws.string() + " --shard " +
                      std::to_string(i) + "/2"));
  }
  ExpectOk(RunQuiet("merge -w " + ws.string()));
}

std::string ReadFile(const fs::path& path) {
  std::ifstream in(path, std::ios::binary);
  return std::string(std::istreambuf_iterator<char>(in), {});
}

TEST(Shards, MergedWorkspaceEqualsOneMachineAndGivesTheSameModel) {
  const fs::path dir = testing::MakeTempDir("shards");
  const fs::path one = dir / "one", sharded = dir / "sharded";
  ExpectOk(RunQuiet("features " + kImages + " -w " + one.string()));
  ExpectOk(RunQuiet("match -w " + one.string()));
  ShardedWorkspace(sharded);
  // The rest of matching (the focal check) runs on the merged workspace.
  ExpectOk(RunQuiet("match -w " + sharded.string()));
  const auto a = Contents(one / "database.db");
  const auto b = Contents(sharded / "database.db");
  ASSERT_EQ(a.size(), b.size());
  for (const auto& [table, rows] : a) {
    ASSERT_TRUE(b.count(table)) << table;
    EXPECT_EQ(rows.size(), b.at(table).size()) << table;
    EXPECT_TRUE(rows == b.at(table)) << "table " << table << " differs";
  }
  EXPECT_EQ(a.at("images").size(), 11u);
  EXPECT_EQ(a.at("two_view_geometries").size(), 55u);

  // Without a Slurm run, `vantage status` says which shards finished.
  const testing::CommandRun status =
      testing::RunVantage("status " + sharded.string());
  EXPECT_EQ(status.exit_code, 0) << status.output;
  EXPECT_NE(status.output.find("features-2-of-3: finished"), std::string::npos)
      << status.output;
  EXPECT_NE(status.output.find("match-1-of-2: finished"), std::string::npos)
      << status.output;

  // Merging again adds nothing.
  const testing::CommandRun again =
      testing::RunVantage("merge -w " + sharded.string());
  ExpectOk(again);
  EXPECT_NE(again.output.find("0 images and 0 pairs added"), std::string::npos)
      << again.output;

  // The same model from both.
  for (const fs::path& ws : {one, sharded}) {
    ExpectOk(RunQuiet("map " + kImages + " -w " + ws.string() + " -o " +
                      (ws.string() + "-model")));
  }
  EXPECT_GT(ReadFile(dir / "one-model" / "points.ply").size(), 10000u);
  EXPECT_EQ(ReadFile(dir / "one-model" / "points.ply"),
            ReadFile(dir / "sharded-model" / "points.ply"));
}

// A merge that must refuse: non-zero exit, a message naming `names`, and
// the workspace not even created.
void ExpectRefused(const fs::path& ws, const std::string& names) {
  const testing::CommandRun run =
      testing::RunVantage("merge -w " + ws.string());
  EXPECT_NE(run.exit_code, 0) << run.output;
  EXPECT_NE(run.output.find(names), std::string::npos) << run.output;
  EXPECT_FALSE(fs::exists(ws / "database.db"))
      << "the refused merge created the workspace";
}

void SetMeta(const fs::path& db, const std::string& key,
             const std::string& value) {
  sqlite3* handle = nullptr;
  ASSERT_EQ(sqlite3_open(db.c_str(), &handle), SQLITE_OK);
  const std::string sql =
      "UPDATE meta SET value = '" + value + "' WHERE key = '" + key + "'";
  EXPECT_EQ(sqlite3_exec(handle, sql.c_str(), nullptr, nullptr, nullptr),
            SQLITE_OK);
  sqlite3_close(handle);
}

TEST(Shards, MergeRefusesBadShardsByName) {
  const fs::path dir = testing::MakeTempDir("shards-bad");
  auto shard = [](const fs::path& ws, int i, int n, const std::string& extra) {
    ExpectOk(RunQuiet("features " + kImages + " -w " + ws.string() +
                      " --shard " + std::to_string(i) + "/" +
                      std::to_string(n) + extra));
  };
  const std::string s0 = "features-0-of-2", s1 = "features-1-of-2";
  {  // unfinished (killed or still running)
    const fs::path ws = dir / "unfinished";
    shard(ws, 0, 2, "");
    shard(ws, 1, 2, "");
    SetMeta(ws / "shards" / s1 / "database.db", "shard_finished", "false");
    ExpectRefused(ws, s1 + "/database.db: the shard has not finished");
    fs::remove(ws / "shards" / s1 / "report.json");
    EXPECT_NE(testing::RunVantage("status " + ws.string())
                  .output.find(s1 + ": not finished"),
              std::string::npos);
    // Rerunning the shard finishes it (nothing left to extract) and the
    // merge goes through.
    shard(ws, 1, 2, "");
    ExpectOk(RunQuiet("merge -w " + ws.string()));
  }
  {  // half-written or corrupt file
    const fs::path ws = dir / "corrupt";
    shard(ws, 0, 2, "");
    shard(ws, 1, 2, "");
    const fs::path file = ws / "shards" / s0 / "database.db";
    std::ofstream(file, std::ios::binary | std::ios::trunc) << "not sqlite";
    ExpectRefused(ws, s0 + "/database.db");
  }
  {  // one shard missing
    const fs::path ws = dir / "missing";
    shard(ws, 1, 2, "");
    ExpectRefused(ws, "features shards missing: 0 of 0..1");
  }
  {  // other extraction options in one shard
    const fs::path ws = dir / "options";
    shard(ws, 0, 2, "");
    shard(ws, 1, 2, " --max-features 2000");
    ExpectRefused(ws, s1 + "/database.db: extracted with other options");
  }
  {  // a shard of another folder
    const fs::path ws = dir / "folder";
    const fs::path copy = dir / "copy";
    fs::create_directories(copy);
    for (const auto& f : fs::directory_iterator(kImages)) {
      fs::copy_file(f.path(), copy / f.path().filename());
    }
    shard(ws, 0, 2, "");
    ExpectOk(RunQuiet("features " + copy.string() + " -w " + ws.string() +
                      " --shard 1/2"));
    ExpectRefused(ws, s1 + "/database.db: a shard of " + copy.string());
  }
  {  // a match shard cut from an older selection
    const fs::path ws = dir / "selection";
    ShardedWorkspace(ws);
    // Another selection since: sequential pairs instead of exhaustive.
    ExpectOk(RunQuiet("match -w " + ws.string() +
                      " --matcher sequential --overlap 2 --select-only"));
    const testing::CommandRun run =
        testing::RunVantage("merge -w " + ws.string());
    EXPECT_NE(run.exit_code, 0) << run.output;
    EXPECT_NE(run.output.find("match-0-of-2/database.db: cut from another pair "
                              "selection"),
              std::string::npos)
        << run.output;
  }
  // Bad --shard values.
  for (const std::string bad : {"2/2", "-1/2", "1", "a/b", "0/0"}) {
    const testing::CommandRun run =
        testing::RunVantage("features " + kImages + " -w " +
                            (dir / "x").string() + " --shard " + bad);
    EXPECT_NE(run.exit_code, 0) << bad;
    EXPECT_NE(run.output.find("--shard '" + bad + "'"), std::string::npos)
        << run.output;
  }
}

// --mapper clustered on one machine keeps each cluster's result in the
// workspace: `vantage status` counts them, and a rerun after one was lost
// (a run killed before that cluster finished) maps only that one and gives
// the same model to the byte.
TEST(ClusteredOnOneMachine, ARerunMapsOnlyTheClustersNotKept) {
  const fs::path dir = testing::MakeTempDir("clustered");
  const fs::path ws = dir / "ws";
  const std::string run = "reconstruct " + kImages + " -w " + ws.string() +
                          " --mapper clustered --cluster-images 6 --quiet -o ";
  const testing::CommandRun first =
      testing::RunVantage(run + (dir / "a").string());
  ASSERT_EQ(first.exit_code, 0) << first.output;
  const testing::CommandRun status =
      testing::RunVantage("status " + ws.string());
  EXPECT_NE(status.output.find("clusters: 2 mapped"), std::string::npos)
      << status.output;
  std::vector<fs::path> kept;
  for (const auto& entry : fs::directory_iterator(ws / "clusters")) {
    kept.push_back(entry.path());
  }
  ASSERT_EQ(kept.size(), 2u);
  fs::remove(kept[0]);
  const testing::CommandRun second =
      testing::RunVantage(run + (dir / "b").string());
  ASSERT_EQ(second.exit_code, 0) << second.output;
  EXPECT_NE(ReadFile(dir / "b" / "report.json").find("\"mapped_before\": 1"),
            std::string::npos);
  EXPECT_TRUE(fs::exists(kept[0]));  // mapped again and kept
  const std::string ply = ReadFile(dir / "a" / "points.ply");
  EXPECT_GT(ply.size(), 10000u);
  EXPECT_EQ(ply, ReadFile(dir / "b" / "points.ply"));
  fs::remove_all(dir);
}

}  // namespace
}  // namespace vantage
