// The diagnosis of a bundle adjustment (BaSymptom) as JSON, for
// `vantage ba --json` and reconstruct's report.json alike.
#pragma once

#include <nlohmann/json.hpp>
#include <vector>

#include "ba/bundle_adjustment.h"

namespace vantage {

inline nlohmann::json DiagnosisToJson(const std::vector<BaSymptom>& diagnosis) {
  nlohmann::json out = nlohmann::json::array();
  for (const BaSymptom& d : diagnosis) {
    nlohmann::json j = {{"symptom", d.name},
                        {"present", d.present},
                        {"value", d.value},
                        {"threshold", d.threshold},
                        {"measured", d.measured}};
    if (d.present) {
      j["likely_cause"] = d.cause;
      j["fix"] = d.fix;
    }
    out.push_back(j);
  }
  return out;
}

}  // namespace vantage
