// The cost-against-time plot: the runs' cost traces written to a CSV next to
// the PNG, then drawn by tools/plot_cost_time.py (matplotlib).
#pragma once

#include <string>
#include <vector>

#include "tools/bench/bench_row.h"

namespace vantage::bench {

// "out/bench.png" -> "out/bench-traces.csv".
std::string TracesCsvPath(const std::string& png_path);

// One line per trace point: problem,solver,side,seconds,cost. Throws
// std::runtime_error if `path` cannot be written.
void WriteTracesCsv(const std::vector<BenchRow>& rows, const std::string& path);

// Runs `python` `script` TRACES_CSV PNG. Empty on success, else why not in
// one line.
std::string PlotCostTraces(const std::string& python, const std::string& script,
                           const std::string& traces_csv,
                           const std::string& png_path);

}  // namespace vantage::bench
