#include "tools/bench/ceres_report_parser.h"

#include <cctype>
#include <cstdlib>
#include <map>
#include <optional>
#include <sstream>
#include <stdexcept>

namespace vantage::bench {
namespace {

// A FullReport line is a label, a run of two or more spaces, then values:
// "  Linear solver                      1.583047 (50)".
struct LabeledLine {
  std::string label;
  std::string rest;
};

LabeledLine SplitLabel(const std::string& line) {
  const size_t begin = line.find_first_not_of(' ');
  if (begin == std::string::npos) return {};
  size_t end = line.find_last_not_of(" \r");
  const std::string text = line.substr(begin, end - begin + 1);
  const size_t gap = text.find("  ");
  if (gap == std::string::npos) return {text, ""};
  return {text.substr(0, gap), text.substr(text.find_first_not_of(' ', gap))};
}

std::vector<std::string> Tokens(const std::string& text) {
  std::istringstream in(text);
  std::vector<std::string> tokens;
  for (std::string token; in >> token;) tokens.push_back(token);
  return tokens;
}

std::optional<double> ToDouble(const std::string& token) {
  if (token.empty()) return std::nullopt;
  char* end = nullptr;
  const double value = std::strtod(token.c_str(), &end);
  if (*end != '\0') return std::nullopt;
  return value;
}

bool IsUnsigned(const std::string& token) {
  if (token.empty()) return false;
  for (char c : token) {
    if (!std::isdigit(static_cast<unsigned char>(c))) return false;
  }
  return true;
}

// "iter cost cost_change |gradient| |step| tr_ratio tr_radius ls_iter
// iter_time total_time": ten numbers, the first and eighth integers.
std::optional<CeresIteration> ParseIterationLine(const std::string& line) {
  const std::vector<std::string> t = Tokens(line);
  if (t.size() != 10 || !IsUnsigned(t[0]) || !IsUnsigned(t[7])) {
    return std::nullopt;
  }
  double v[10];
  for (int i = 0; i < 10; ++i) {
    const std::optional<double> value = ToDouble(t[i]);
    if (!value) return std::nullopt;
    v[i] = *value;
  }
  CeresIteration it;
  it.iteration = static_cast<int>(v[0]);
  it.cost = v[1];
  it.cost_change = v[2];
  it.gradient_norm = v[3];
  it.step_norm = v[4];
  it.tr_ratio = v[5];
  it.tr_radius = v[6];
  it.linear_solver_iterations = static_cast<int>(v[7]);
  it.iteration_seconds = v[8];
  it.total_seconds = v[9];
  return it;
}

// The first value after the label, e.g. 0.562525 of "0.562525 (44)".
std::optional<double> FirstNumber(const std::string& rest) {
  const std::vector<std::string> t = Tokens(rest);
  if (t.empty()) return std::nullopt;
  return ToDouble(t[0]);
}

enum class Section { kSetup, kCost, kTime, kEnd };

// The key of a label whose first value is a number: "Initial" and "Final"
// only under "Cost:", the times only under "Time (in seconds):", the step
// counts anywhere.
std::optional<std::string> NumericKey(Section section,
                                      const std::string& label) {
  static const std::map<std::string, std::string> kCost = {
      {"Initial", "initial"}, {"Final", "final"}};
  static const std::map<std::string, std::string> kTime = {
      {"Preprocessor", "preprocessor"},
      {"Residual only evaluation", "residual"},
      {"Jacobian & residual evaluation", "jacobian"},
      {"Linear solver", "linear_solver_time"},
      {"Minimizer", "minimizer"},
      {"Total", "total"}};
  static const std::map<std::string, std::string> kAnywhere = {
      {"Successful steps", "successful"},
      {"Unsuccessful steps", "unsuccessful"}};
  const std::map<std::string, std::string>* maps[] = {
      section == Section::kCost ? &kCost : nullptr,
      section == Section::kTime ? &kTime : nullptr, &kAnywhere};
  for (const auto* labels : maps) {
    if (labels == nullptr) continue;
    const auto it = labels->find(label);
    if (it != labels->end()) return it->second;
  }
  return std::nullopt;
}

double Require(const std::map<std::string, double>& values,
               const std::string& key, const char* what) {
  const auto it = values.find(key);
  if (it == values.end()) {
    throw std::runtime_error(std::string("Ceres report has no ") + what);
  }
  return it->second;
}

}  // namespace

CeresReport ParseCeresReport(const std::string& text) {
  CeresReport report;
  std::map<std::string, double> values;
  Section section = Section::kSetup;
  std::istringstream lines(text);
  for (std::string line; std::getline(lines, line);) {
    if (section == Section::kSetup && report.linear_solver.empty()) {
      if (std::optional<CeresIteration> it = ParseIterationLine(line)) {
        report.table.push_back(*it);
        continue;
      }
    }
    const LabeledLine l = SplitLabel(line);
    if (l.label == "Cost:") {
      section = Section::kCost;
    } else if (l.label == "Time (in seconds):") {
      section = Section::kTime;
    } else if (l.label == "Termination:") {
      const std::vector<std::string> t = Tokens(l.rest);
      if (!t.empty()) report.termination = t[0];
      section = Section::kEnd;
    } else if (section == Section::kSetup && l.label == "Linear solver") {
      const std::vector<std::string> t = Tokens(l.rest);  // Given, Used
      if (!t.empty()) report.linear_solver = t.back();
    } else {
      if (const std::optional<std::string> key = NumericKey(section, l.label)) {
        const std::optional<double> value = FirstNumber(l.rest);
        if (!value) {
          throw std::runtime_error("Ceres report: bad value in line \"" + line +
                                   "\"");
        }
        values[*key] = *value;
      }
    }
  }

  if (report.linear_solver.empty()) {
    throw std::runtime_error("Ceres report has no \"Linear solver\" line");
  }
  report.initial_cost = Require(values, "initial", "\"Initial\" cost");
  report.final_cost = Require(values, "final", "\"Final\" cost");
  report.successful_steps = static_cast<int>(
      Require(values, "successful", "\"Successful steps\" line"));
  report.unsuccessful_steps = static_cast<int>(
      Require(values, "unsuccessful", "\"Unsuccessful steps\" line"));
  report.preprocessor_seconds =
      Require(values, "preprocessor", "\"Preprocessor\" time");
  report.residual_seconds =
      Require(values, "residual", "\"Residual only evaluation\" time");
  report.jacobian_seconds =
      Require(values, "jacobian", "\"Jacobian & residual evaluation\" time");
  report.linear_solver_seconds =
      Require(values, "linear_solver_time", "\"Linear solver\" time");
  report.minimizer_seconds = Require(values, "minimizer", "\"Minimizer\" time");
  report.total_seconds = Require(values, "total", "\"Total\" time");
  if (report.termination.empty()) {
    throw std::runtime_error("Ceres report has no \"Termination:\" line");
  }
  report.iterations = report.successful_steps + report.unsuccessful_steps - 1;
  if (report.iterations < 0) {
    throw std::runtime_error("Ceres report counts no minimizer iterations");
  }
  return report;
}

std::vector<std::pair<double, double>> AcceptedCostTrace(
    const CeresReport& report) {
  std::vector<std::pair<double, double>> trace;
  double current = 0;
  for (const CeresIteration& it : report.table) {
    if (it.iteration == 0 || it.tr_ratio > kCeresMinRelativeDecrease) {
      current = it.cost;
    }
    trace.emplace_back(it.total_seconds, current);
  }
  return trace;
}

}  // namespace vantage::bench
