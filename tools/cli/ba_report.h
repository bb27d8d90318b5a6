// How a bundle adjustment summary is shown: a human table or JSON.
#pragma once

#include <nlohmann/json.hpp>
#include <ostream>
#include <string>

#include "ba/bundle_adjustment.h"

namespace vantage::cli {

nlohmann::json BaSummaryToJson(const BundleAdjustmentSummary& summary);
void PrintBaSummary(const BundleAdjustmentSummary& summary, std::ostream& out);

}  // namespace vantage::cli
