// Helpers of the pipeline tests: temporary folders, small copies of the
// real fountain images, and running the `vantage` binary as a child.
#pragma once

#include <array>
#include <string>
#include <vector>

#include "io/workspace/workspace_database.h"
#include "tests/support/temp_dir.h"

namespace vantage::testing {

using TempDir = ScopedTempDir;  // tests/support/temp_dir.h

std::string FountainDir();  // the real images; empty if absent

// Writes the first `count` fountain images into `dir`, longest side
// `max_side` px (JPEG). Returns false if the dataset is absent.
bool WriteSmallFountain(const std::string& dir, int count, int max_side);
// K of the fountain scaled like WriteSmallFountain's images, "fx,fy,cx,cy".
std::string SmallFountainIntrinsics(int max_side);

struct ChildResult {
  int exit_code = -1;  // -1 if killed by a signal
  std::string out;     // stdout and stderr, in that order
};

// Runs VANTAGE_BINARY with `args` and waits for it.
ChildResult RunVantage(const std::vector<std::string>& args);

// Starts VANTAGE_BINARY with `args` without waiting; stdout and stderr go
// to `log_path`. Returns the child's pid.
int StartVantage(const std::vector<std::string>& args,
                 const std::string& log_path);
// Waits for a child started by StartVantage; its exit code, -1 if killed.
int WaitChild(int pid);

// Number of rows of `table` in the workspace database, read with the plain
// SQLite API while another process may be writing; -1 if unreadable yet.
int CountRows(const std::string& database, const std::string& table);

// Every stored table of a workspace, except the commit timestamps, as
// comparable text; equal workspaces give equal strings.
std::string DumpWorkspace(const std::string& folder);

// "" if equal, else the first differing line of each.
std::string FirstDifference(const std::string& a, const std::string& b);

std::string ReadFile(const std::string& path);

inline bool Contains(const std::string& text, const std::string& part) {
  return text.find(part) != std::string::npos;
}

}  // namespace vantage::testing
