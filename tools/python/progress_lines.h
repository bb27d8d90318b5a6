// The pipeline reports progress as text lines on a std::ostream
// (pipeline/base/progress.h: "features: 3 / 11 images, 2.1 s, ETA 5.4 s").
// A Python caller wants them as calls with numbers, so the log stream of a
// run is this buffer: every complete line goes to a sink, and the
// progress lines are parsed back into their counts. No Python here.
#pragma once

#include <cstddef>
#include <functional>
#include <mutex>
#include <optional>
#include <streambuf>
#include <string>

namespace vantage::python {

// One line of a run's log.
struct ProgressLine {
  std::string stage;  // "features", "match", "mapper", ... ("" if none)
  // Set for a counted progress line ("N / TOTAL unit, ..."), empty for a
  // note or a warning.
  std::optional<size_t> done;
  std::optional<size_t> total;
  std::string unit;  // "images", "pairs", "images registered", ...
  std::string line;  // the whole line, as the CLI prints it
};

// "features: 3 / 11 images, 2.1 s, ETA 5.4 s" -> features, 3, 11, images;
// any other line keeps only its "stage:" prefix, if it has one.
ProgressLine ParseProgressLine(const std::string& line);

// A streambuf that hands every complete line (without its '\n') to `sink`,
// one at a time: the pipeline writes from worker threads, and the sink may
// take a lock of its own (Python's GIL). Carriage returns count as line
// ends (a progress bar redraw) and empty lines are dropped.
class LineSinkBuffer : public std::streambuf {
 public:
  explicit LineSinkBuffer(std::function<void(const std::string&)> sink);
  // Sends a last line that has no '\n' yet.
  void FlushPartialLine();

 protected:
  int_type overflow(int_type c) override;
  std::streamsize xsputn(const char* s, std::streamsize n) override;

 private:
  void PutLocked(char c);

  std::function<void(const std::string&)> sink_;
  std::string pending_;
  std::mutex mutex_;
};

}  // namespace vantage::python
