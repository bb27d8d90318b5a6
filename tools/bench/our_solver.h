// Our side of the benchmark: `vantage ba PROBLEM ... --json` run as a child
// process, exactly as the reference is run, and its JSON report read.
#pragma once

#include <string>
#include <vector>

#include "tools/bench/solver_run.h"

namespace vantage::bench {

// `vantage_executable` ba PROBLEM --solver S --loss L --threads N
// --max-iterations K --json.
std::vector<std::string> OurCommand(const std::string& vantage_executable,
                                    const std::string& problem,
                                    const std::string& solver,
                                    const std::string& loss, int threads,
                                    int max_iterations);

// Reads the one JSON object `ba --json` prints: "iterations", "final_cost"
// and "time"."total_s" are required; "initial_cost", "final_rms_px",
// "termination", "linear_solver", the other times and "cost_trace"
// ([[seconds, cost], ...]) are read when present. Throws std::runtime_error
// saying what is wrong. Process measurements are left unset.
SolverRun ParseOurReport(const std::string& json_text);

// Runs ours once (stdout and stderr kept in `work_prefix`.json and .err).
SolverRun RunOurs(const std::vector<std::string>& command,
                  const std::string& work_prefix);

}  // namespace vantage::bench
