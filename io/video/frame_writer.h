// A decoded video frame kept as a lossless PNG that appears complete or not
// at all (written to a temporary name, then renamed), so that a killed
// extraction never leaves a half-written frame for the feature stage.
#pragma once

#include <opencv2/core.hpp>
#include <string>

namespace vantage {

// "frame-000123.png": the frame's decoding index, zero-padded so that name
// order is time order (the sequential matcher pairs images in name order).
std::string FrameFileName(int64_t index);

// Throws IoError "PATH: reason" if the file cannot be written (a full disk,
// a read-only workspace).
void WriteFramePng(const cv::Mat& image, const std::string& path);

}  // namespace vantage
