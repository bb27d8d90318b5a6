#include "tools/bench/plain_text_cache.h"

#include <bzlib.h>
#include <unistd.h>

#include <cstdint>
#include <cstdio>
#include <filesystem>
#include <memory>
#include <stdexcept>

#include "pipeline/base/error.h"

namespace vantage::bench {
namespace fs = std::filesystem;
namespace {

struct FileCloser {
  void operator()(FILE* f) const { std::fclose(f); }
};
using File = std::unique_ptr<FILE, FileCloser>;

bool EndsWith(const std::string& s, const std::string& suffix) {
  return s.size() >= suffix.size() &&
         s.compare(s.size() - suffix.size(), suffix.size(), suffix) == 0;
}

// FNV-1a: a name that stays the same from one build to the next.
std::string PathHash(const std::string& path) {
  uint64_t h = 14695981039346656037ull;
  for (unsigned char c : path) {
    h = (h ^ c) * 1099511628211ull;
  }
  char hex[17];
  std::snprintf(hex, sizeof(hex), "%016llx",
                static_cast<unsigned long long>(h));
  return std::string(hex, 8);
}

// Copies one bzip2 stream from `in` to `out`; returns the bytes read past the
// stream's end (the start of the next stream, if any).
std::string CopyStream(FILE* in, FILE* out, const std::string& leftover,
                       const std::string& from) {
  int bz_error = BZ_OK;
  std::string unused = leftover;
  BZFILE* bz = BZ2_bzReadOpen(&bz_error, in, 0, 0, unused.data(),
                              static_cast<int>(unused.size()));
  if (bz_error != BZ_OK) {
    throw InputError(from + ": cannot start bzip2 decompression");
  }
  char buffer[1 << 16];
  while (bz_error == BZ_OK) {
    const int n = BZ2_bzRead(&bz_error, bz, buffer, sizeof(buffer));
    if ((bz_error == BZ_OK || bz_error == BZ_STREAM_END) && n > 0 &&
        std::fwrite(buffer, 1, n, out) != static_cast<size_t>(n)) {
      BZ2_bzReadClose(&bz_error, bz);
      throw std::runtime_error("cannot write the decompressed copy of " + from);
    }
  }
  if (bz_error != BZ_STREAM_END) {
    BZ2_bzReadClose(&bz_error, bz);
    throw InputError(from + ": not a valid bzip2 file (truncated or corrupt)");
  }
  void* rest = nullptr;
  int rest_size = 0;
  BZ2_bzReadGetUnused(&bz_error, bz, &rest, &rest_size);
  std::string next(static_cast<char*>(rest), rest_size);
  BZ2_bzReadClose(&bz_error, bz);
  return next;
}

}  // namespace

void DecompressBzip2(const std::string& from, const std::string& to) {
  File in(std::fopen(from.c_str(), "rb"));
  if (!in) throw InputError(from + ": cannot open");
  File out(std::fopen(to.c_str(), "wb"));
  if (!out) throw std::runtime_error("cannot write " + to);
  std::string leftover;
  do {
    leftover = CopyStream(in.get(), out.get(), leftover, from);
    if (leftover.empty()) {  // another stream may follow in the file
      const int c = std::fgetc(in.get());
      if (c == EOF) break;
      leftover.push_back(static_cast<char>(c));
    }
  } while (true);
  if (std::fclose(out.release()) != 0) {
    throw std::runtime_error("cannot write " + to);
  }
}

std::string PlainTextProblem(const std::string& problem,
                             const std::string& cache_dir) {
  if (!fs::is_regular_file(problem)) {
    throw InputError(problem + ": no such file");
  }
  if (!EndsWith(problem, ".bz2")) return problem;

  std::string name = fs::path(problem).filename().string();
  name = name.substr(0, name.size() - 4);
  if (EndsWith(name, ".txt")) name = name.substr(0, name.size() - 4);
  const std::string absolute =
      fs::absolute(problem).lexically_normal().string();
  const fs::path cached =
      fs::path(cache_dir) / (name + "-" + PathHash(absolute) + ".txt");
  std::error_code ec;
  if (fs::is_regular_file(cached, ec) && fs::file_size(cached, ec) > 0 &&
      fs::last_write_time(cached, ec) > fs::last_write_time(problem)) {
    return cached.string();
  }
  fs::create_directories(cache_dir);
  const std::string temporary =
      cached.string() + ".tmp" + std::to_string(getpid());
  try {
    DecompressBzip2(problem, temporary);
  } catch (...) {
    fs::remove(temporary, ec);
    throw;
  }
  fs::rename(temporary, cached);
  return cached.string();
}

}  // namespace vantage::bench
