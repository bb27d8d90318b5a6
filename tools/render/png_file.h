// PNG pictures written whole or not at all (io/files/atomic_write.h).
#pragma once

#include <opencv2/core.hpp>
#include <string>

namespace vantage {

// Throws InputError "PATH: problem" when the picture cannot be encoded or
// the file cannot be written.
void WritePngAtomically(const cv::Mat& picture, const std::string& path);

}  // namespace vantage
