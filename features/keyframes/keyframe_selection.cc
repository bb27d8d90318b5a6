#include "features/keyframes/keyframe_selection.h"

#include <algorithm>
#include <cmath>
#include <functional>
#include <limits>

#include "pipeline/base/median.h"

namespace vantage {

namespace {

bool Collapsed(const FrameMeasurement& m, const KeyframeOptions& o) {
  return m.tracked < o.min_tracked ||
         m.tracked_fraction < o.min_tracked_fraction;
}

// One segment of continuous tracking, frames [first, last], with P (rule 2)
// per frame.
class Segment {
 public:
  Segment(const std::vector<FrameMeasurement>& frames,
          const std::vector<double>& sharpness, const KeyframeOptions& o,
          size_t first, size_t last)
      : sharpness_(sharpness), o_(o), first_(first), last_(last) {
    parallax_.resize(last - first + 1, 0.0);
    for (size_t i = first + 1; i <= last; ++i) {
      const double step = frames[i].step_parallax;
      parallax_[i - first] = P(i - 1) + (step >= o.noise_parallax ? step : 0.0);
    }
  }

  double P(size_t frame) const { return parallax_[frame - first_]; }
  double Total() const { return P(last_); }

  void Select(KeepReason start, KeepReason end,
              std::vector<KeptFrame>* kept) const {
    const double T = o_.target_parallax;
    const double w = o_.window * T;
    // Rule 5: near the segment's start.
    size_t last_kept = Pick(first_, LastWithin(first_, P(first_) + w),
                            [&](size_t i) { return P(i) - P(first_); });
    kept->push_back(Kept(last_kept, start, 0));
    // Rule 6: every target parallax.
    for (;;) {
      const double base = P(last_kept);
      size_t from = last_kept + 1;
      while (from <= last_ && P(from) - base < T - w) ++from;
      if (from > last_) break;
      const size_t to = std::max(from, LastWithin(from, base + T + w));
      const size_t chosen =
          Pick(from, to, [&](size_t i) { return std::abs(P(i) - base - T); });
      kept->push_back(Kept(chosen, KeepReason::kParallax, P(chosen) - base));
      last_kept = chosen;
    }
    // Rule 7: the end, if it moved since.
    const double base = P(last_kept);
    if (Total() - base >= w) {
      const double lowest = std::max(Total() - w, base + w);
      size_t from = last_kept + 1;
      while (P(from) < lowest) ++from;  // stops at last_ at the latest
      const size_t chosen =
          Pick(from, last_, [&](size_t i) { return Total() - P(i); });
      kept->push_back(Kept(chosen, end, P(chosen) - base));
    }
  }

 private:
  // The last frame from `from` on whose P is at most `limit` (`from` - 1
  // if none).
  size_t LastWithin(size_t from, double limit) const {
    size_t i = from;
    while (i <= last_ && P(i) <= limit) ++i;
    return i - 1;
  }

  // Rule 4 on the candidates [from, to] (at least one).
  size_t Pick(size_t from, size_t to,
              const std::function<double(size_t)>& distance) const {
    to = std::max(from, to);
    double best = 0;
    for (size_t i = from; i <= to; ++i) best = std::max(best, sharpness_[i]);
    size_t chosen = from;
    double nearest = std::numeric_limits<double>::infinity();
    for (size_t i = from; i <= to; ++i) {
      if (sharpness_[i] < o_.sharpness_ratio * best) continue;
      const double d = distance(i);
      if (d < nearest) {
        nearest = d;
        chosen = i;
      }
    }
    return chosen;
  }

  KeptFrame Kept(size_t frame, KeepReason reason, double parallax) const {
    return {frame, reason, parallax, sharpness_[frame]};
  }

  const std::vector<double>& sharpness_;
  const KeyframeOptions& o_;
  size_t first_, last_;
  std::vector<double> parallax_;
};

}  // namespace

std::string KeyframeOptions::Check() const {
  if (!(target_parallax > 0 && target_parallax < 1)) {
    return "target parallax outside (0, 1) of the diagonal";
  }
  if (!(window > 0 && window < 0.5)) return "window outside (0, 0.5)";
  if (!(sharpness_ratio >= 0 && sharpness_ratio <= 1)) {
    return "sharpness ratio outside [0, 1]";
  }
  if (sharpness_frames < 1) return "sharpness median over no frames";
  if (min_tracked < 1) return "minimum tracked features below 1";
  if (!(min_tracked_fraction >= 0 && min_tracked_fraction <= 1)) {
    return "minimum tracked fraction outside [0, 1]";
  }
  if (!(noise_parallax >= 0 && noise_parallax < target_parallax)) {
    return "noise parallax outside [0, target)";
  }
  if (min_segment_frames < 1) return "minimum segment below 1 frame";
  return "";
}

const char* ToString(KeepReason reason) {
  switch (reason) {
    case KeepReason::kStart:
      return "start";
    case KeepReason::kParallax:
      return "parallax";
    case KeepReason::kBeforeCollapse:
      return "before_collapse";
    case KeepReason::kAfterCollapse:
      return "after_collapse";
    case KeepReason::kEnd:
      return "end";
  }
  return "?";
}

std::vector<double> RelativeSharpness(
    const std::vector<FrameMeasurement>& frames, int window_frames) {
  const size_t n = frames.size();
  const size_t half = static_cast<size_t>(std::max(0, window_frames / 2));
  std::vector<double> relative(n, 1.0);
  std::vector<double> around;
  for (size_t i = 0; i < n; ++i) {
    around.clear();
    const size_t from = i >= half ? i - half : 0;
    const size_t to = std::min(n - 1, i + half);
    for (size_t j = from; j <= to; ++j) around.push_back(frames[j].sharpness);
    const double median = Median(around);
    // A run of blank frames has no sharpness to compare with.
    if (median > 0) relative[i] = frames[i].sharpness / median;
  }
  return relative;
}

KeyframeSelection SelectKeyframes(const std::vector<FrameMeasurement>& frames,
                                  const KeyframeOptions& options) {
  KeyframeSelection selection;
  if (frames.empty()) return selection;
  const std::vector<double> sharpness =
      RelativeSharpness(frames, options.sharpness_frames);
  const size_t n = frames.size();
  size_t first = 0;
  for (size_t i = 1; i <= n; ++i) {
    const bool collapse = i < n && Collapsed(frames[i], options);
    if (i < n && !collapse) continue;
    // Frames [first, i - 1] are one segment.
    selection.collapses += collapse ? 1 : 0;
    ++selection.segments;
    const size_t last = i - 1;
    if (last - first + 1 >= static_cast<size_t>(options.min_segment_frames)) {
      const Segment segment(frames, sharpness, options, first, last);
      selection.total_parallax += segment.Total();
      segment.Select(
          first == 0 ? KeepReason::kStart : KeepReason::kAfterCollapse,
          last == n - 1 ? KeepReason::kEnd : KeepReason::kBeforeCollapse,
          &selection.kept);
    }
    first = i;
  }
  return selection;
}

}  // namespace vantage
