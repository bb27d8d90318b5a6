// Runs a program as a child process and measures it the way the BA benchmark
// measures both solvers: wall time from fork until the child is reaped, and
// the child's peak resident set size from wait4()'s rusage.
#pragma once

#include <cstdint>
#include <string>
#include <vector>

namespace vantage::bench {

struct ChildResult {
  bool started = false;        // fork and exec succeeded
  int exit_code = -1;          // exit status; -1 if it did not exit normally
  int term_signal = 0;         // signal that ended it, 0 if none
  double wall_seconds = 0;     // fork until wait4() returned
  int64_t peak_rss_bytes = 0;  // ru_maxrss of the child, in bytes
  std::string error;  // why it did not start or did not succeed, else empty

  bool Succeeded() const { return started && exit_code == 0; }
};

// Runs argv (argv[0] is searched in PATH unless it contains a '/') with stdin
// from /dev/null and stdout / stderr written to the given files (truncated;
// an empty path means /dev/null). Waits for it to end.
//
// ru_maxrss also counts the anonymous memory the child inherits at fork,
// before exec replaces it, so the figure includes this process' own resident
// heap; keep the caller small.
ChildResult RunChild(const std::vector<std::string>& argv,
                     const std::string& stdout_path,
                     const std::string& stderr_path);

// The whole file, or an empty string if it cannot be read.
std::string ReadTextFile(const std::string& path);

// The last non-empty line of `text`, at most `max_chars` long.
std::string LastLine(const std::string& text, size_t max_chars = 200);

// The line of a failed child's stderr most likely to say why: the last one
// mentioning "error" or "Check failed", else the first non-empty one; at
// most `max_chars` long.
std::string ReasonLine(const std::string& text, size_t max_chars = 200);

}  // namespace vantage::bench
