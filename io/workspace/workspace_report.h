// report.json in a workspace folder: one section per command ("features",
// "match") holding the summary of its latest run.
#pragma once

#include <nlohmann/json.hpp>
#include <string>

namespace vantage {

// The report's contents; an empty object if there is none yet or it is not
// valid JSON (it is a summary we wrote, not data anything depends on).
nlohmann::json ReadWorkspaceReport(const std::string& folder);

// Replaces `section` with `summary`, keeping the other sections. Written to
// a temporary name and renamed, so readers never see half a report.
// Throws InputError if the folder is not writable.
void UpdateWorkspaceReport(const std::string& folder,
                           const std::string& section,
                           const nlohmann::json& summary);

}  // namespace vantage
