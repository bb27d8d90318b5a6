// Small files (reports, summaries) that appear complete or not at all: the
// bytes go to PATH.tmp, which is then renamed over PATH
// (io/files/output_file.h).
#pragma once

#include <string>
#include <string_view>

namespace vantage {

// Throws InputError "PATH: problem" if the file cannot be written.
void WriteFileAtomically(const std::string& path, std::string_view contents);

}  // namespace vantage
