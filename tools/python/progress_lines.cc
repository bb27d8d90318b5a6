#include "tools/python/progress_lines.h"

#include <regex>
#include <utility>

namespace vantage::python {

ProgressLine ParseProgressLine(const std::string& line) {
  // Progress::Status(): "LABEL: DONE / TOTAL UNIT, ELAPSED[, ETA ...]".
  static const std::regex counted(R"(^([^:\s]+): (\d+) / (\d+) ([^,]+),.*$)");
  static const std::regex labelled(R"(^([^:\s]+): .*$)");
  ProgressLine out;
  out.line = line;
  std::smatch m;
  if (std::regex_match(line, m, counted)) {
    out.stage = m[1];
    out.done = std::stoull(m[2]);
    out.total = std::stoull(m[3]);
    out.unit = m[4];
  } else if (std::regex_match(line, m, labelled)) {
    out.stage = m[1];
  }
  return out;
}

LineSinkBuffer::LineSinkBuffer(std::function<void(const std::string&)> sink)
    : sink_(std::move(sink)) {}

void LineSinkBuffer::FlushPartialLine() {
  std::lock_guard<std::mutex> lock(mutex_);
  PutLocked('\n');
}

LineSinkBuffer::int_type LineSinkBuffer::overflow(int_type c) {
  if (traits_type::eq_int_type(c, traits_type::eof())) {
    return traits_type::not_eof(c);
  }
  std::lock_guard<std::mutex> lock(mutex_);
  PutLocked(traits_type::to_char_type(c));
  return c;
}

std::streamsize LineSinkBuffer::xsputn(const char* s, std::streamsize n) {
  std::lock_guard<std::mutex> lock(mutex_);
  for (std::streamsize i = 0; i < n; ++i) PutLocked(s[i]);
  return n;
}

void LineSinkBuffer::PutLocked(char c) {
  if (c != '\n' && c != '\r') {
    pending_ += c;
    return;
  }
  if (pending_.empty()) return;
  std::string line;
  std::swap(line, pending_);
  sink_(line);
}

}  // namespace vantage::python
