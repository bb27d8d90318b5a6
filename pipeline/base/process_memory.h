// Peak resident memory of this process, for summaries and benchmarks.
#pragma once

#include <cstddef>
#include <fstream>
#include <string>

namespace vantage {

// VmHWM from /proc/self/status in bytes; 0 where it is not available.
inline size_t PeakMemoryBytes() {
  std::ifstream status("/proc/self/status");
  std::string key;
  while (status >> key) {
    if (key == "VmHWM:") {
      size_t kib = 0;
      status >> kib;
      return kib * 1024;
    }
    status.ignore(1 << 12, '\n');
  }
  return 0;
}

}  // namespace vantage
