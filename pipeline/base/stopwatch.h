// Wall-clock seconds since a start: the one timer behind every stage's,
// step's and image's duration in report.json and the summaries. It reads
// steady_clock, so a change of the system clock (NTP, a laptop waking up)
// never makes a duration negative or jump.
#pragma once

#include <chrono>

namespace vantage {

class Stopwatch {
 public:
  Stopwatch() : start_(std::chrono::steady_clock::now()) {}

  // Seconds since construction or the last Restart().
  double Seconds() const {
    return std::chrono::duration<double>(std::chrono::steady_clock::now() -
                                         start_)
        .count();
  }
  void Restart() { start_ = std::chrono::steady_clock::now(); }
  // Seconds() then Restart(): the time of one lap of a loop.
  double Lap() {
    const auto now = std::chrono::steady_clock::now();
    const double seconds = std::chrono::duration<double>(now - start_).count();
    start_ = now;
    return seconds;
  }

 private:
  std::chrono::steady_clock::time_point start_;
};

}  // namespace vantage
