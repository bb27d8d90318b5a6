// The benchmark's results as an aligned text table and as CSV (the same rows;
// the CSV has full precision and a few more columns).
#pragma once

#include <ostream>
#include <string>
#include <vector>

#include "tools/bench/bench_row.h"

namespace vantage::bench {

// The legend of the table's columns, one line each.
std::vector<std::string> TableLegend();

void PrintTable(const std::vector<BenchRow>& rows, std::ostream& out);

// Throws std::runtime_error if `path` cannot be written.
void WriteCsv(const std::vector<BenchRow>& rows, const std::string& path);

}  // namespace vantage::bench
