#include "features/keyframes/frame_motion.h"

#include <algorithm>
#include <cmath>
#include <opencv2/imgproc.hpp>
#include <opencv2/video/tracking.hpp>

#include "pipeline/base/median.h"

namespace vantage {

namespace {

cv::Mat GreyAtTrackingSize(const cv::Mat& bgr, int tracking_size) {
  cv::Mat grey;
  if (bgr.channels() == 3) {
    cv::cvtColor(bgr, grey, cv::COLOR_BGR2GRAY);
  } else {
    grey = bgr;
  }
  const int longer = std::max(grey.cols, grey.rows);
  if (longer <= tracking_size) return grey;
  const double scale = static_cast<double>(tracking_size) / longer;
  cv::Mat small;
  // INTER_AREA averages instead of aliasing, so the Laplacian measures the
  // frame's blur, not the resampling's.
  cv::resize(grey, small, cv::Size(), scale, scale, cv::INTER_AREA);
  return small;
}

double LaplacianVariance(const cv::Mat& grey) {
  cv::Mat laplacian;
  cv::Laplacian(grey, laplacian, CV_32F);
  cv::Scalar mean, stddev;
  cv::meanStdDev(laplacian, mean, stddev);
  return stddev[0] * stddev[0];
}

}  // namespace

std::string FrameMotionOptions::Check() const {
  if (tracking_size < 64) return "tracking size below 64 px";
  if (max_corners < 8) return "fewer than 8 corners per frame";
  if (!(min_corner_distance > 0 && min_corner_distance < 0.5)) {
    return "corner distance outside (0, 0.5) of the diagonal";
  }
  if (!(max_forward_backward > 0)) return "forward-backward tolerance <= 0";
  return "";
}

FrameMotionMeter::FrameMotionMeter(const FrameMotionOptions& options)
    : options_(options) {}

FrameMeasurement FrameMotionMeter::Measure(const cv::Mat& frame_bgr) {
  const cv::Mat grey = GreyAtTrackingSize(frame_bgr, options_.tracking_size);
  const double diagonal = std::hypot(grey.cols, grey.rows);
  FrameMeasurement m;
  m.sharpness = LaplacianVariance(grey);
  if (previous_.empty()) {
    m.tracked_fraction = 1;  // the first frame; `tracked` set below
  } else if (corners_.empty() || previous_.size() != grey.size()) {
    // Nothing to follow (a blank frame before this one) or a stream that
    // changed size: tracking collapsed.
    m.tracked = 0;
    m.tracked_fraction = 0;
  } else {
    std::vector<cv::Point2f> forward, back;
    std::vector<uchar> ok_forward, ok_back;
    std::vector<float> errors;
    const cv::Size window(21, 21);
    const int levels = 3;  // follows steps up to ~10% of the diagonal
    const cv::TermCriteria stop(cv::TermCriteria::COUNT | cv::TermCriteria::EPS,
                                30, 0.01);
    cv::calcOpticalFlowPyrLK(previous_, grey, corners_, forward, ok_forward,
                             errors, window, levels, stop);
    cv::calcOpticalFlowPyrLK(grey, previous_, forward, back, ok_back, errors,
                             window, levels, stop);
    const double tolerance = options_.max_forward_backward * diagonal;
    std::vector<double> steps;
    for (size_t i = 0; i < corners_.size(); ++i) {
      if (!ok_forward[i] || !ok_back[i]) continue;
      if (cv::norm(back[i] - corners_[i]) > tolerance) continue;
      steps.push_back(cv::norm(forward[i] - corners_[i]) / diagonal);
    }
    m.tracked = static_cast<int>(steps.size());
    m.tracked_fraction = static_cast<double>(steps.size()) / corners_.size();
    m.step_parallax = steps.empty() ? 0 : Median(steps);
  }
  std::vector<cv::Point2f> corners;
  cv::goodFeaturesToTrack(grey, corners, options_.max_corners, 0.01,
                          options_.min_corner_distance * diagonal);
  if (previous_.empty()) m.tracked = static_cast<int>(corners.size());
  previous_ = grey;
  corners_ = std::move(corners);
  return m;
}

}  // namespace vantage
