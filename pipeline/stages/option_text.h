// Option values as text for workspace fingerprints and reports: the
// shortest decimal that reads back as the same double ("0.8", not
// "0.80000000000000004"), so stored options stay readable in messages.
#pragma once

#include <cstdio>
#include <cstdlib>
#include <string>

namespace vantage {

inline std::string OptionText(double value) {
  char text[32];
  for (int precision = 1; precision <= 17; ++precision) {
    std::snprintf(text, sizeof(text), "%.*g", precision, value);
    if (std::strtod(text, nullptr) == value) break;
  }
  return text;
}

}  // namespace vantage
