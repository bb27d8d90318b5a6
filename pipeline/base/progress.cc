#include "pipeline/base/progress.h"

#include <unistd.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <iostream>

namespace vantage {
namespace {

constexpr int kBarWidth = 24;
// A terminal redraw costs little, but hundreds a second would flicker.
constexpr auto kMinRedraw = std::chrono::milliseconds(100);

ProgressMode Resolve(ProgressMode mode, const std::ostream& out) {
  if (mode != ProgressMode::kAuto) return mode;
  const bool tty = &out == &std::cerr && isatty(STDERR_FILENO) == 1;
  return tty ? ProgressMode::kBar : ProgressMode::kLines;
}

}  // namespace

std::string FormatDuration(double seconds) {
  char text[32];
  if (seconds < 10) {
    std::snprintf(text, sizeof(text), "%.1f s", seconds);
  } else if (seconds < 60) {
    std::snprintf(text, sizeof(text), "%.0f s", seconds);
  } else if (seconds < 3600) {
    const int s = static_cast<int>(std::lround(seconds));
    std::snprintf(text, sizeof(text), "%d min %02d s", s / 60, s % 60);
  } else {
    const int m = static_cast<int>(std::lround(seconds / 60));
    std::snprintf(text, sizeof(text), "%d h %02d min", m / 60, m % 60);
  }
  return text;
}

Progress::Progress(std::string label, std::string unit, size_t total,
                   std::ostream& out, ProgressMode mode)
    : label_(std::move(label)),
      unit_(std::move(unit)),
      total_(total),
      out_(out),
      mode_(Resolve(mode, out)),
      start_(std::chrono::steady_clock::now()) {
  // A bar from the start, so a slow first unit does not look like a hang.
  if (mode_ == ProgressMode::kBar && total_ > 0) {
    std::lock_guard<std::mutex> lock(mutex_);
    Show(/*force=*/true);
  }
}

Progress::~Progress() { Finish(); }

double Progress::ElapsedSeconds() const {
  return std::chrono::duration<double>(std::chrono::steady_clock::now() -
                                       start_)
      .count();
}

std::string Progress::Status() const {
  std::lock_guard<std::mutex> lock(mutex_);
  return StatusLocked();
}

std::string Progress::StatusLocked() const {
  const double elapsed = ElapsedSeconds();
  std::string status = std::to_string(done_) + " / " + std::to_string(total_) +
                       " " + unit_ + ", " + FormatDuration(elapsed);
  if (done_ > 0 && done_ < total_) {
    const double eta = elapsed / done_ * (total_ - done_);
    status += ", ETA " + FormatDuration(eta);
  }
  return status;
}

void Progress::Advance(size_t count) {
  std::lock_guard<std::mutex> lock(mutex_);
  done_ += count;
  Show(done_ >= total_);
}

void Progress::Update(size_t done) {
  std::lock_guard<std::mutex> lock(mutex_);
  done_ = done;
  Show(done_ >= total_);
}

void Progress::Note(const std::string& line) {
  std::lock_guard<std::mutex> lock(mutex_);
  if (bar_drawn_) out_ << "\r\033[K";  // clear the bar, then redraw below
  out_ << line << "\n";
  if (bar_drawn_) Show(/*force=*/true);
  out_.flush();
}

void Progress::Info(const std::string& line) {
  if (mode_ != ProgressMode::kQuiet) Note(line);
}

void Progress::Finish() {
  std::lock_guard<std::mutex> lock(mutex_);
  if (finished_) return;
  finished_ = true;
  if (bar_drawn_) out_ << "\n" << std::flush;
}

void Progress::Show(bool force) {
  if (mode_ == ProgressMode::kQuiet || finished_) return;
  const auto now = std::chrono::steady_clock::now();
  const std::string status = StatusLocked();
  if (mode_ == ProgressMode::kLines) {
    // A log gets a line per hundredth of the total at most (a thousand
    // pairs make a hundred lines, not a thousand), and the last one.
    const long percent =
        total_ == 0 ? 100 : static_cast<long>(done_ * 100 / total_);
    // (Forced, the last line still prints once: a stage that reports its
    // total again, as the global mapper's images all placed at once, does
    // not repeat it.)
    if (percent == last_line_percent_ && (!force || done_ == last_line_done_)) {
      return;
    }
    last_line_percent_ = percent;
    last_line_done_ = done_;
    out_ << label_ << ": " << status << "\n" << std::flush;
    return;
  }
  if (!force && bar_drawn_ && now - last_draw_ < kMinRedraw) return;
  last_draw_ = now;
  const size_t filled =
      total_ == 0 ? kBarWidth
                  : std::min<size_t>(kBarWidth, done_ * kBarWidth / total_);
  out_ << "\r\033[K" << label_ << " [" << std::string(filled, '#')
       << std::string(kBarWidth - filled, '-') << "] " << status << std::flush;
  bar_drawn_ = true;
}

}  // namespace vantage
