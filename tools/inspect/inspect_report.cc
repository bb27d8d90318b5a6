#include "tools/inspect/inspect_report.h"

namespace vantage {

InspectReport BuildInspectReport(
    const InspectInput& input, const InspectInput* other,
    CloudAlignment alignment, const CloudStatisticsOptions& cloud_options,
    const ReconstructionStatisticsOptions& model_options) {
  InspectReport report;
  report.path = input.path;
  report.model_dir = input.model_dir;
  report.report_path = input.report_path;
  report.frame = input.frame;
  report.units = input.units;
  report.cloud = ComputeCloudStatistics(input.cloud, cloud_options);
  if (input.model) {
    report.model = ComputeReconstructionStatistics(
        *input.model, input.report ? &*input.report : nullptr, model_options);
  }
  if (other) {
    report.other_path = other->path;
    report.comparison =
        CompareClouds(input.cloud, input.model ? &*input.model : nullptr,
                      other->cloud, other->model ? &*other->model : nullptr,
                      alignment, cloud_options.threads);
  }
  return report;
}

}  // namespace vantage
