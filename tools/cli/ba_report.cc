#include "tools/cli/ba_report.h"

#include "ba/diagnosis_json.h"

#include <iomanip>

namespace vantage::cli {

namespace {

void PrintDiagnosis(const std::vector<BaSymptom>& diagnosis,
                    std::ostream& out) {
  if (diagnosis.empty()) return;
  int present = 0;
  for (const BaSymptom& d : diagnosis) present += d.present;
  out << "Diagnosis: "
      << (present ? std::to_string(present) + " symptom(s)"
                  : std::string("no symptom"))
      << "\n";
  for (const BaSymptom& d : diagnosis) {
    out << "  [" << (d.present ? "FIRES" : "ok   ") << "] " << d.name << ": "
        << d.measured << "\n";
    if (d.present) {
      out << "          likely cause: " << d.cause << "\n"
          << "          fix: " << d.fix << "\n";
    }
  }
}

}  // namespace

nlohmann::json BaSummaryToJson(const BundleAdjustmentSummary& s) {
  nlohmann::json j;
  j["iterations"] = s.iterations;
  j["successful_iterations"] = s.successful_iterations;
  j["initial_cost"] = s.initial_cost;
  j["final_cost"] = s.final_cost;
  j["initial_rms_px"] = s.initial_rms_px;
  j["final_rms_px"] = s.final_rms_px;
  j["termination"] = s.termination;
  j["usable"] = s.usable;
  j["linear_solver"] = s.linear_solver;
  j["backend"] = s.backend;
  j["num_cameras"] = s.num_cameras;
  j["num_points"] = s.num_points;
  j["num_residuals"] = s.num_residuals;
  j["num_observations"] = s.num_residuals / 2;
  j["num_parameters"] = s.num_parameters;
  j["time"] = {{"total_s", s.total_seconds},
               {"jacobian_s", s.jacobian_seconds},
               {"residual_s", s.residual_seconds},
               {"linear_solver_s", s.linear_solver_seconds},
               {"setup_s", s.setup_seconds},
               {"covariance_s", s.covariance_seconds},
               {"diagnosis_s", s.diagnosis_seconds}};
  j["peak_memory_bytes"] = s.peak_memory_bytes;
  j["cost_trace"] = s.cost_trace;
  j["diagnosis"] = DiagnosisToJson(s.diagnosis);
  if (!s.uncertainty.empty()) {
    j["sigma2_px2"] = s.sigma2;
    nlohmann::json per_image = nlohmann::json::array();
    for (const auto& [id, u] : s.uncertainty) {
      per_image.push_back({{"image_id", id},
                           {"position_std", u.position_std},
                           {"rotation_std_deg", u.rotation_std_deg}});
    }
    j["pose_uncertainty"] = per_image;
  }
  return j;
}

void PrintBaSummary(const BundleAdjustmentSummary& s, std::ostream& out) {
  const auto row = [&out](const char* name) -> std::ostream& {
    return out << "  " << std::left << std::setw(22) << name;
  };
  out << std::setprecision(6);
  out << "Bundle adjustment (" << s.backend << ", " << s.linear_solver << ")\n";
  row("cameras / points") << s.num_cameras << " / " << s.num_points << "\n";
  row("observations") << s.num_residuals / 2 << "\n";
  row("iterations") << s.iterations << " (" << s.successful_iterations
                    << " successful)\n";
  row("cost") << s.initial_cost << " -> " << s.final_cost << "\n";
  row("RMS error (px)") << s.initial_rms_px << " -> " << s.final_rms_px << "\n";
  row("termination") << s.termination << "\n";
  row("time: total (s)") << s.total_seconds << "\n";
  row("time: jacobians (s)") << s.jacobian_seconds << "\n";
  row("time: linear solver (s)") << s.linear_solver_seconds << "\n";
  row("peak memory (MB)") << s.peak_memory_bytes / 1e6 << "\n";
  if (!s.uncertainty.empty()) {
    row("sigma (px)") << std::sqrt(s.sigma2) << "\n";
    double worst_pos = 0, worst_rot = 0;
    for (const auto& [id, u] : s.uncertainty) {
      worst_pos = std::max(worst_pos, u.position_std);
      worst_rot = std::max(worst_rot, u.rotation_std_deg);
    }
    row("max position std") << worst_pos << "\n";
    row("max rotation std (deg)") << worst_rot << "\n";
  }
  PrintDiagnosis(s.diagnosis, out);
}

}  // namespace vantage::cli
