#include "tools/bench/cost_plot.h"

#include <cstdio>
#include <filesystem>
#include <fstream>
#include <stdexcept>

#include "tools/bench/child_process.h"

namespace vantage::bench {
namespace fs = std::filesystem;

std::string TracesCsvPath(const std::string& png_path) {
  fs::path path(png_path);
  const std::string stem = path.stem().string();
  return (path.parent_path() / (stem + "-traces.csv")).string();
}

void WriteTracesCsv(const std::vector<BenchRow>& rows,
                    const std::string& path) {
  std::ofstream csv(path);
  if (!csv) throw std::runtime_error("cannot write " + path);
  csv << "problem,solver,side,seconds,cost\n";
  for (const BenchRow& row : rows) {
    if (!row.run.ok) continue;
    for (const auto& [seconds, cost] : row.run.cost_trace) {
      char numbers[64];
      std::snprintf(numbers, sizeof(numbers), "%.6f,%.9g", seconds, cost);
      csv << row.problem << "," << row.solver << "," << row.side << ","
          << numbers << "\n";
    }
  }
  csv.flush();
  if (!csv) throw std::runtime_error("cannot write " + path);
}

std::string PlotCostTraces(const std::string& python, const std::string& script,
                           const std::string& traces_csv,
                           const std::string& png_path) {
  if (!fs::is_regular_file(script))
    return "plot script " + script + " not found";
  const std::string log = traces_csv + ".log";
  const ChildResult child =
      RunChild({python, script, traces_csv, png_path}, "", log);
  if (child.Succeeded()) return "";
  const std::string last = LastLine(ReadTextFile(log));
  return child.error + (last.empty() ? "" : ": " + last);
}

}  // namespace vantage::bench
