// Histograms drawn as PNG bar charts (title, labelled axes, counts), for
// `vantage inspect --plots DIR`.
#pragma once

#include <string>
#include <vector>

namespace vantage {

struct Histogram {
  std::string title;    // e.g. "Track length"
  std::string x_label;  // e.g. "images per point"
  std::string y_label = "count";
  std::vector<double> edges;   // bin i is [edges[i], edges[i + 1])
  std::vector<double> counts;  // one per bin: edges.size() - 1 of them
};

// Written through a temporary name and a rename; throws InputError naming
// the file when it cannot be written, std::invalid_argument when counts and
// edges disagree.
void WriteHistogramPng(const Histogram& histogram, const std::string& path,
                       int width = 900, int height = 540);

}  // namespace vantage
