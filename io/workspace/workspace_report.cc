#include "io/workspace/workspace_report.h"

#include <filesystem>
#include <fstream>

#include "io/files/output_file.h"

namespace vantage {
namespace {

std::string ReportPath(const std::string& folder) {
  return (std::filesystem::path(folder) / "report.json").string();
}

}  // namespace

nlohmann::json ReadWorkspaceReport(const std::string& folder) {
  std::ifstream in(ReportPath(folder));
  if (!in) return nlohmann::json::object();
  nlohmann::json report =
      nlohmann::json::parse(in, nullptr, /*allow_exceptions=*/false);
  return report.is_object() ? report : nlohmann::json::object();
}

void UpdateWorkspaceReport(const std::string& folder,
                           const std::string& section,
                           const nlohmann::json& summary) {
  nlohmann::json report = ReadWorkspaceReport(folder);
  report[section] = summary;
  io_internal::OutputFile out(ReportPath(folder),
                              io_internal::OutputFile::Compression::kNone);
  out.Write(report.dump(2) + "\n");
  out.Commit();
}

}  // namespace vantage
