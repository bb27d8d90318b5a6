#include "features/keyframes/keyframe_selection.h"

#include <algorithm>
#include <cmath>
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
    const double inf = std::numeric_limits<double>::infinity();
    // Rule 5: near the segment's start.
    size_t last_kept = Choose(first_, P(first_), P(first_), inf);
    kept->push_back(Kept(last_kept, start, 0));
    // Rule 6: every target parallax, once a frame reaches the window.
    for (;;) {
      const double base = P(last_kept);
      if (Total() - base < T - w) break;
      const size_t chosen = Choose(last_kept + 1, base + T, -inf, inf);
      kept->push_back(Kept(chosen, KeepReason::kParallax, P(chosen) - base));
      last_kept = chosen;
    }
    // Rule 7: the end, if it moved since.
    const double base = P(last_kept);
    if (Total() - base >= w) {
      const size_t chosen = Choose(last_kept + 1, Total(), base + w, Total());
      kept->push_back(Kept(chosen, end, P(chosen) - base));
    }
  }

 private:
  // Rule 4 on the frames from `begin` on whose P is within the window of
  // `aim` and within [floor, cap]; when no candidate is as sharp as
  // `min_sharpness` of the frames around it (a blurred stretch), again on
  // the wide window (rule 4b). Some frame from `begin` on must reach the
  // window's lower end.
  size_t Choose(size_t begin, double aim, double floor, double cap) const {
    const double T = o_.target_parallax;
    size_t from, to;
    Candidates(begin, std::max(aim - o_.window * T, floor),
               std::min(aim + o_.window * T, cap), &from, &to);
    size_t chosen = Pick(from, to, aim);
    if (sharpness_[chosen] >= o_.min_sharpness) return chosen;
    Candidates(begin, std::max(aim - o_.wide_window * T, floor),
               std::min(aim + o_.wide_window * T, cap), &from, &to);
    const size_t wide = Pick(from, to, aim);
    return sharpness_[wide] > sharpness_[chosen] ? wide : chosen;
  }

  // The frames [from, to] from `begin` on whose P is in [lo, hi]; when one
  // step jumps over the whole range, the first frame past `lo` alone.
  void Candidates(size_t begin, double lo, double hi, size_t* from,
                  size_t* to) const {
    size_t f = begin;
    while (f < last_ && P(f) < lo) ++f;
    size_t t = f;
    while (t < last_ && P(t + 1) <= hi) ++t;
    *from = f;
    *to = t;
  }

  // Rule 4 on the candidates [from, to]: the sharp enough one nearest the
  // aim.
  size_t Pick(size_t from, size_t to, double aim) const {
    double best = 0;
    for (size_t i = from; i <= to; ++i) best = std::max(best, sharpness_[i]);
    size_t chosen = from;
    double nearest = std::numeric_limits<double>::infinity();
    for (size_t i = from; i <= to; ++i) {
      if (sharpness_[i] < o_.sharpness_ratio * best) continue;
      const double d = std::abs(P(i) - aim);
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
  if (!(wide_window >= window && wide_window < 1)) {
    return "wide window outside [window, 1)";
  }
  if (!(min_sharpness >= 0)) return "minimum sharpness below 0";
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
