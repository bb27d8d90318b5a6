// An output file that appears complete or not at all: bytes go to
// PATH + ".tmp", optionally through bzip2, and Commit() renames it over PATH.
// Readers of PATH therefore never see a half-written file (this is not a
// durability guarantee across power loss: there is no fsync). Private to io/.
#pragma once

#include <cstdio>
#include <string>
#include <string_view>

namespace vantage::io_internal {

class OutputFile {
 public:
  enum class Compression { kNone, kBzip2 };

  // Throws IoError "PATH: cannot create ...: OS error".
  OutputFile(const std::string& path, Compression compression);
  // Without Commit() (an exception on the way) the temporary is removed.
  ~OutputFile();
  OutputFile(const OutputFile&) = delete;
  OutputFile& operator=(const OutputFile&) = delete;

  void Write(std::string_view bytes);  // throws IoError
  void Commit();                       // throws IoError

 private:
  // Closes the stream and the file; returns false if any of it failed.
  bool Close(bool abandon);
  [[noreturn]] void Fail(const std::string& problem);

  std::string path_;
  std::string tmp_path_;
  FILE* file_ = nullptr;
  void* bz_ = nullptr;  // a BZFILE*; bzlib.h stays out of this header
  bool committed_ = false;
};

// Appends bytes to `buffer` and writes them out in large chunks, so that
// formatting code can append small pieces without a call per number.
class ChunkedWriter {
 public:
  explicit ChunkedWriter(OutputFile* out) : out_(out) {
    buffer_.reserve(kChunk + 256);
  }
  void Append(std::string_view bytes) {
    buffer_.append(bytes.data(), bytes.size());
    if (buffer_.size() >= kChunk) Flush();
  }
  void Flush() {
    out_->Write(buffer_);
    buffer_.clear();
  }

 private:
  static constexpr size_t kChunk = size_t{1} << 20;
  OutputFile* out_;
  std::string buffer_;
};

}  // namespace vantage::io_internal
