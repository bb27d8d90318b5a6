// What every fuzz harness shares: the fuzzed bytes written to a file (our
// parsers read paths, as the CLI gives them), and the one rule checked on
// every input: a parser either returns or throws InputError. Any other
// exception escapes to libFuzzer (or the replay driver) as a crash, and
// so do the sanitizers' reports.
#pragma once

#include <unistd.h>

#include <cstdint>
#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <string>
#include <string_view>

#include "pipeline/base/error.h"
#include "tests/support/temp_dir.h"

namespace vantage::fuzz {

// A folder of this process's own under /dev/shm (memory, no disk wear at
// thousands of inputs a second) or the temporary folder, removed at exit.
inline const std::filesystem::path& ScratchDir() {
  static const testing::ScopedTempDir dir("fuzz", [] {
    std::error_code ec;
    return std::filesystem::is_directory("/dev/shm", ec)
               ? std::filesystem::path("/dev/shm")
               : std::filesystem::path();
  }());
  return dir.path();
}

// Writes `bytes` to `path`, replacing it; aborts if it cannot (the harness,
// not the parser, would be at fault).
inline void WriteBytes(const std::filesystem::path& path,
                       std::string_view bytes) {
  FILE* f = std::fopen(path.c_str(), "wb");
  // An empty view may have no data pointer, which fwrite must not get
  // (UBSan: nonnull argument), even for zero bytes.
  if (f == nullptr ||
      (!bytes.empty() &&
       std::fwrite(bytes.data(), 1, bytes.size(), f) != bytes.size()) ||
      std::fclose(f) != 0) {
    std::perror(path.c_str());
    std::abort();
  }
}

// `bytes` as the file ScratchDir()/name; returns its path.
inline std::string ScratchFile(const std::string& name,
                               std::string_view bytes) {
  const std::filesystem::path path = ScratchDir() / name;
  WriteBytes(path, bytes);
  return path.string();
}

inline std::string_view AsText(const uint8_t* data, size_t size) {
  return std::string_view(reinterpret_cast<const char*>(data), size);
}

// Runs `parse`; an InputError is the expected answer to a bad input and is
// checked to say something (one line naming the problem).
template <typename Parse>
void ExpectOnlyInputErrors(Parse&& parse) {
  try {
    parse();
  } catch (const InputError& e) {
    if (std::string_view(e.what()).empty()) {
      std::fprintf(stderr, "InputError with an empty message\n");
      std::abort();
    }
  }
}

}  // namespace vantage::fuzz
