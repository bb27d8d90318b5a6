#include "features/geometry/chance_inliers.h"

#include <algorithm>
#include <cmath>

namespace vantage {
namespace {

double LogChoose(int n, int k) {
  return std::lgamma(n + 1.0) - std::lgamma(k + 1.0) - std::lgamma(n - k + 1.0);
}

// Below this the chance is taken as this: a threshold larger than the
// image would make every match an inlier, and the test meaningless.
constexpr double kMaxChance = 0.5;

}  // namespace

double LogFalseAlarms(int n, int k, int sample_size, double p) {
  if (k <= sample_size || n <= sample_size) return 0;  // nothing beyond fit
  p = std::clamp(p, 1e-300, kMaxChance);
  return std::log(static_cast<double>(n - sample_size)) + LogChoose(n, k) +
         LogChoose(k, sample_size) + (k - sample_size) * std::log(p);
}

double EpipolarChance(double threshold_px, double width, double height) {
  const double area = width * height;
  if (!(area > 0)) return kMaxChance;
  return std::min(kMaxChance,
                  2 * threshold_px * std::hypot(width, height) / area);
}

double PointChance(double threshold_px, double width, double height) {
  const double area = width * height;
  if (!(area > 0)) return kMaxChance;
  return std::min(kMaxChance, M_PI * threshold_px * threshold_px / area);
}

}  // namespace vantage
