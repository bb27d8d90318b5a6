// Progress of a long stage ("features: 3 / 11 images, 12 s, ETA 30 s"):
// a carriage-return bar on a terminal, one line per update otherwise (logs,
// pipes, CI; at most one per hundredth of the total), nothing when quiet.
// Warnings go through Note() so that they do not tear the bar. Thread-safe:
// workers may call Update().
#pragma once

#include <chrono>
#include <cstddef>
#include <mutex>
#include <ostream>
#include <string>

namespace vantage {

enum class ProgressMode {
  kAuto,   // kBar if the stream is a terminal (stderr only), else kLines
  kLines,  // one line per update, at most one per hundredth of the total
  kBar,    // one line redrawn in place
  kQuiet,  // only Note() prints
};

class Progress {
 public:
  // `out` is usually std::cerr; kAuto tests whether stderr is a terminal
  // when `out` is std::cerr and picks kLines for any other stream.
  Progress(std::string label, std::string unit, size_t total, std::ostream& out,
           ProgressMode mode = ProgressMode::kAuto);
  ~Progress();  // ends the bar's line if Finish() was not called
  Progress(const Progress&) = delete;
  Progress& operator=(const Progress&) = delete;

  void Advance(size_t count = 1);  // `count` more units done
  void Update(size_t done);        // `done` units done in all
  // Prints a line of its own (a warning), above the bar if there is one;
  // also when quiet.
  void Note(const std::string& line);
  // The same for information, which quiet mode leaves out.
  void Info(const std::string& line);
  void Finish();  // ends the bar's line; no more updates are expected

  ProgressMode mode() const { return mode_; }
  double ElapsedSeconds() const;
  // "N / total unit, elapsed, ETA", as printed.
  std::string Status() const;

 private:
  // Both with mutex_ held.
  void Show(bool force);
  std::string StatusLocked() const;

  const std::string label_;
  const std::string unit_;
  const size_t total_;
  std::ostream& out_;
  ProgressMode mode_;
  const std::chrono::steady_clock::time_point start_;
  std::chrono::steady_clock::time_point last_draw_{};
  size_t done_ = 0;
  long last_line_percent_ = -1;  // kLines: the hundredth last printed
  size_t last_line_done_ = 0;    // ... and the count it printed
  bool bar_drawn_ = false;
  bool finished_ = false;
  mutable std::mutex mutex_;
};

// "0.4 s", "12 s", "4 min 05 s", "1 h 02 min".
std::string FormatDuration(double seconds);

}  // namespace vantage
