// The scaling benchmarks' subcommands: `vantage bench-mapper` maps a
// synthetic street and reports its pose errors (and writes COLMAP's input
// for the same street), `vantage bench-retrieval` times the exact
// nearest-image search; bad sizes are one-line errors.
#include <gtest/gtest.h>

#include <regex>
#include <string>

#include "tests/support/temp_dir.h"
#include "tests/support/vantage_cli.h"

namespace vantage {
namespace {

double Field(const std::string& output, const std::string& key) {
  const std::regex re(key + "=([0-9.e+-]+)");
  std::smatch m;
  if (!std::regex_search(output, m, re)) return -1;
  return std::stod(m[1]);
}

TEST(BenchCommands, BenchMapperMapsTheStreetToTheTruth) {
  const testing::CommandRun run = testing::RunVantage(
      "bench-mapper --images 40 --mapper global 2>/dev/null");
  ASSERT_EQ(run.exit_code, 0) << run.output;
  EXPECT_EQ(Field(run.output, "registered"), 40);
  EXPECT_LT(Field(run.output, "median_rotation_deg"), 0.1);
  EXPECT_GT(Field(run.output, "mapping_seconds"), 0);
}

// The reference for COLMAP's mapper holds the same street: its database
// imports with every image and verified pair bench-mapper mapped, and its
// truth scores our model (written beside it) as bench-mapper did.
TEST(BenchCommands, BenchMapperWritesTheSameStreetForColmap) {
  const testing::ScopedTempDir dir("bench-mapper-colmap");
  const std::string ref = (dir.path() / "ref").string();
  const testing::CommandRun run = testing::RunVantage(
      "bench-mapper --images 40 --mapper global --colmap-reference " + ref +
      " 2>/dev/null");
  ASSERT_EQ(run.exit_code, 0) << run.output;
  const testing::CommandRun imported =
      testing::RunVantage("import-colmap-db " + ref + "/database.db -w " +
                          (dir.path() / "ws").string());
  ASSERT_EQ(imported.exit_code, 0) << imported.output;
  const std::string pairs =
      std::to_string(static_cast<int>(Field(run.output, "pairs")));
  EXPECT_NE(imported.output.find("40 images"), std::string::npos)
      << imported.output;
  EXPECT_NE(imported.output.find("(" + pairs + " verified"), std::string::npos)
      << imported.output << " against pairs=" << pairs;
  const testing::CommandRun scored =
      testing::RunVantage("evaluate " + ref + "/vantage --gt " + ref +
                          "/gt --json " + (dir.path() / "eval.json").string());
  ASSERT_EQ(scored.exit_code, 0) << scored.output;
  EXPECT_NE(scored.output.find("40 of 40 ground-truth images"),
            std::string::npos)
      << scored.output;
  // The evaluation's own median, printed with four decimals.
  const std::regex median_row("median +([0-9.]+)");
  std::smatch m;
  ASSERT_TRUE(std::regex_search(scored.output, m, median_row)) << scored.output;
  EXPECT_NEAR(std::stod(m[1]), Field(run.output, "median_rotation_deg"), 1e-4);
}

TEST(BenchCommands, BenchRetrievalTimesTheSearchAndRefusesBadSizes) {
  const testing::CommandRun run =
      testing::RunVantage("bench-retrieval --images 300 --dims 512");
  ASSERT_EQ(run.exit_code, 0) << run.output;
  EXPECT_EQ(Field(run.output, "images"), 300);
  EXPECT_NEAR(Field(run.output, "rows_mb"), 300 * 512 * 4 / 1048576.0, 1e-3);
  EXPECT_GT(Field(run.output, "seconds"), 0);
  // The inverted file on random rows (no near neighbours: its worst
  // case) against the exact search, 17 lists of which 8 probed (0.71
  // when written).
  const testing::CommandRun ivf = testing::RunVantage(
      "bench-retrieval --images 300 --dims 512 --search ivf --recall");
  ASSERT_EQ(ivf.exit_code, 0) << ivf.output;
  EXPECT_NE(ivf.output.find("search=ivf"), std::string::npos) << ivf.output;
  EXPECT_GT(Field(ivf.output, "recall"), 0.2);
  EXPECT_LT(Field(ivf.output, "recall"), 1.0);
  EXPECT_NE(testing::RunVantage("bench-retrieval --search fast").exit_code, 0);
  const testing::CommandRun bad =
      testing::RunVantage("bench-retrieval --images 1");
  EXPECT_NE(bad.exit_code, 0);
  EXPECT_NE(bad.output.find("--images"), std::string::npos) << bad.output;
}

}  // namespace
}  // namespace vantage
