// Measures each decoded frame of a video for frame selection
// (frame_measurement.h): Shi-Tomasi corners (cv::goodFeaturesToTrack) of the
// previous frame tracked into this one by pyramidal Lucas-Kanade
// (cv::calcOpticalFlowPyrLK), kept when tracking back lands within a
// tolerance of where they started (a cut or a blurred frame makes tracks
// that do not come back), and the variance of the Laplacian. Everything is
// done on a grey copy whose longer side is at most `tracking_size` px, and
// every distance is a fraction of the diagonal, so a video gives the same
// measurements at any resolution.
#pragma once

#include <opencv2/core.hpp>
#include <string>
#include <vector>

#include "features/keyframes/frame_measurement.h"

namespace vantage {

struct FrameMotionOptions {
  // Longer side of the grey frame that is tracked, px: enough corners for
  // a stable median, ~5 ms a frame.
  int tracking_size = 640;
  int max_corners = 400;  // corners detected per frame
  // Corners at least this far apart (fraction of the diagonal; ~7 px at
  // 640x360), so that they spread over the frame.
  double min_corner_distance = 0.01;
  // A track counts when tracking it back ends this close to its start
  // (fraction of the diagonal; ~0.7 px at 640x360).
  double max_forward_backward = 0.001;

  std::string Check() const;  // empty if valid, else what is wrong
};

// Feed the frames in decoding order.
class FrameMotionMeter {
 public:
  explicit FrameMotionMeter(const FrameMotionOptions& options = {});
  FrameMeasurement Measure(const cv::Mat& frame_bgr);

 private:
  FrameMotionOptions options_;
  cv::Mat previous_;                  // grey, at the tracking size
  std::vector<cv::Point2f> corners_;  // of previous_
};

}  // namespace vantage
