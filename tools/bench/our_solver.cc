#include "tools/bench/our_solver.h"

#include <nlohmann/json.hpp>
#include <stdexcept>

#include "tools/bench/child_process.h"

namespace vantage::bench {
namespace {

using nlohmann::json;

// The object's number at `key`, or NaN if absent or null.
double OptionalNumber(const json& object, const char* key) {
  const auto it = object.find(key);
  if (it == object.end() || it->is_null()) return kNotAvailable;
  if (!it->is_number()) {
    throw std::runtime_error(std::string("\"") + key + "\" is not a number");
  }
  return it->get<double>();
}

double RequiredNumber(const json& object, const char* key) {
  if (!object.contains(key)) {
    throw std::runtime_error(std::string("no \"") + key + "\"");
  }
  return OptionalNumber(object, key);
}

std::string OptionalString(const json& object, const char* key) {
  const auto it = object.find(key);
  return it != object.end() && it->is_string() ? it->get<std::string>() : "";
}

// The whole text, or else from the first line that opens an object (in case
// something printed a line before the report).
json ParseObject(const std::string& text) {
  try {
    return json::parse(text);
  } catch (const json::parse_error&) {
    const size_t start = text.rfind("\n{");
    if (start == std::string::npos) throw;
    return json::parse(text.substr(start + 1));
  }
}

}  // namespace

std::vector<std::string> OurCommand(const std::string& vantage_executable,
                                    const std::string& problem,
                                    const std::string& solver,
                                    const std::string& loss, int threads,
                                    int max_iterations) {
  return {vantage_executable,
          "ba",
          problem,
          "--solver",
          solver,
          "--loss",
          loss,
          "--threads",
          std::to_string(threads),
          "--max-iterations",
          std::to_string(max_iterations),
          "--json"};
}

SolverRun ParseOurReport(const std::string& json_text) {
  json report;
  try {
    report = ParseObject(json_text);
  } catch (const json::exception& e) {
    throw std::runtime_error(std::string("not one JSON object: ") + e.what());
  }
  if (!report.is_object()) throw std::runtime_error("not a JSON object");
  if (!report.contains("time") || !report["time"].is_object()) {
    throw std::runtime_error("no \"time\" object");
  }
  const json& time = report["time"];

  SolverRun run;
  const double iterations = RequiredNumber(report, "iterations");
  run.iterations = static_cast<int>(iterations);
  run.initial_cost = OptionalNumber(report, "initial_cost");
  run.final_cost = RequiredNumber(report, "final_cost");
  run.final_rms_px = OptionalNumber(report, "final_rms_px");
  run.solve_seconds = RequiredNumber(time, "total_s");
  run.jacobian_seconds = OptionalNumber(time, "jacobian_s");
  run.linear_solver_seconds = OptionalNumber(time, "linear_solver_s");
  run.termination = OptionalString(report, "termination");
  run.linear_solver = OptionalString(report, "linear_solver");
  if (report.contains("cost_trace")) {
    for (const json& point : report["cost_trace"]) {
      if (!point.is_array() || point.size() != 2 || !point[0].is_number() ||
          !point[1].is_number()) {
        throw std::runtime_error("\"cost_trace\" entry is not [seconds, cost]");
      }
      run.cost_trace.emplace_back(point[0].get<double>(),
                                  point[1].get<double>());
    }
  }
  run.ok = true;
  return run;
}

SolverRun RunOurs(const std::vector<std::string>& command,
                  const std::string& work_prefix) {
  const std::string out = work_prefix + ".json";
  const std::string err = work_prefix + ".err";
  const ChildResult child = RunChild(command, out, err);
  if (!child.Succeeded()) {
    const std::string last = ReasonLine(ReadTextFile(err));
    return FailedRun(child.error + (last.empty() ? "" : ": " + last));
  }
  SolverRun run;
  try {
    run = ParseOurReport(ReadTextFile(out));
  } catch (const std::runtime_error& e) {
    return FailedRun("ba --json report: " + std::string(e.what()) + " (in " +
                     out + ")");
  }
  run.wall_seconds = child.wall_seconds;
  run.peak_rss_bytes = child.peak_rss_bytes;
  return run;
}

}  // namespace vantage::bench
