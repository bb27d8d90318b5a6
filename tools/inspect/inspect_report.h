// Everything `vantage inspect` found, as JSON (--json) or as a short text
// that reads at a glance.
#pragma once

#include <nlohmann/json.hpp>
#include <optional>
#include <ostream>
#include <string>

#include "tools/inspect/cloud_comparison.h"
#include "tools/inspect/cloud_statistics.h"
#include "tools/inspect/inspect_input.h"
#include "tools/inspect/reconstruction_statistics.h"

namespace vantage {

struct InspectReport {
  std::string path;
  std::string model_dir;    // empty for a cloud
  std::string report_path;  // report.json used, if any
  std::string frame;        // the coordinate frame, as the files state it
  std::string units;
  CloudStatistics cloud;
  std::optional<ReconstructionStatistics> model;
  std::string other_path;  // --compare
  std::optional<CloudComparison> comparison;
  double load_seconds = 0;  // reading the input(s), wall clock
  double seconds = 0;       // loading and statistics, wall clock
};

// The statistics of `input` (and the comparison with `other`, if given).
InspectReport BuildInspectReport(
    const InspectInput& input, const InspectInput* other,
    CloudAlignment alignment, const CloudStatisticsOptions& cloud_options,
    const ReconstructionStatisticsOptions& model_options);

nlohmann::json InspectReportToJson(const InspectReport& report);
void PrintInspectReport(const InspectReport& report, std::ostream& out);

}  // namespace vantage
