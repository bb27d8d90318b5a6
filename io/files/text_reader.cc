#include "io/files/text_reader.h"

#include <bzlib.h>
#include <sys/stat.h>

#include <algorithm>
#include <cerrno>
#include <climits>
#include <cstdio>
#include <cstring>

#include "pipeline/base/error.h"

namespace vantage::io_internal {
namespace {

// Large enough that refills are rare and that no sane token is longer.
constexpr size_t kBufferSize = size_t{1} << 20;

using FilePtr = std::unique_ptr<FILE, int (*)(FILE*)>;

bool IsSpace(char c) {
  return c == ' ' || c == '\n' || c == '\r' || c == '\t' || c == '\v' ||
         c == '\f';
}

[[noreturn]] void ThrowReadError(const std::string& path, int error) {
  throw InputError(path + ": cannot read: " + std::strerror(error));
}

}  // namespace

class TokenReader::Source {
 public:
  virtual ~Source() = default;
  // Fills up to `size` bytes; returns 0 only at the end of the input.
  virtual size_t Read(char* data, size_t size) = 0;
};

namespace {

class PlainSource : public TokenReader::Source {
 public:
  PlainSource(FilePtr file, std::string path)
      : file_(std::move(file)), path_(std::move(path)) {}

  size_t Read(char* data, size_t size) override {
    const size_t n = std::fread(data, 1, size, file_.get());
    if (n == 0 && std::ferror(file_.get())) ThrowReadError(path_, errno);
    return n;
  }

 private:
  FilePtr file_;
  std::string path_;
};

// Decompresses with BZ2_bzRead. Several streams back to back (what pbzip2
// and `cat a.bz2 b.bz2` produce) are read as one text, as bzip2 -d does.
class Bzip2Source : public TokenReader::Source {
 public:
  // `sniffed` holds the bytes already read from the file to detect it.
  Bzip2Source(FilePtr file, std::string path, const std::string& sniffed)
      : file_(std::move(file)), path_(std::move(path)) {
    OpenStream(sniffed);
  }

  ~Bzip2Source() override { CloseStream(); }

  size_t Read(char* data, size_t size) override {
    const int chunk = static_cast<int>(std::min<size_t>(size, INT_MAX));
    while (stream_ != nullptr) {
      int error = BZ_OK;
      const int n = BZ2_bzRead(&error, stream_, data, chunk);
      if (error == BZ_STREAM_END) {
        NextStream();
      } else if (error == BZ_IO_ERROR) {
        ThrowReadError(path_, errno);
      } else if (error == BZ_UNEXPECTED_EOF) {
        throw InputError(path_ +
                         ": corrupt bzip2 data (the compressed stream ends "
                         "early)");
      } else if (error != BZ_OK) {
        throw InputError(path_ + ": corrupt bzip2 data");
      }
      if (n > 0) return static_cast<size_t>(n);
    }
    return 0;
  }

 private:
  void OpenStream(const std::string& unused) {
    int error = BZ_OK;
    stream_ = BZ2_bzReadOpen(&error, file_.get(), /*verbosity=*/0,
                             /*small=*/0, const_cast<char*>(unused.data()),
                             static_cast<int>(unused.size()));
    if (error != BZ_OK) {
      CloseStream();
      throw InputError(path_ + ": cannot start bzip2 decompression");
    }
  }

  void CloseStream() {
    if (stream_ == nullptr) return;
    int ignored = BZ_OK;
    BZ2_bzReadClose(&ignored, stream_);
    stream_ = nullptr;
  }

  // Called at the end of one stream: starts the next if any bytes follow.
  void NextStream() {
    int error = BZ_OK;
    void* unused = nullptr;
    int num_unused = 0;
    BZ2_bzReadGetUnused(&error, stream_, &unused, &num_unused);
    // Copied because closing the stream frees the bytes it points to.
    std::string leftover(static_cast<const char*>(unused),
                         error == BZ_OK ? num_unused : 0);
    CloseStream();
    if (leftover.empty()) {
      const int c = std::fgetc(file_.get());
      if (c == EOF) {
        if (std::ferror(file_.get())) ThrowReadError(path_, errno);
        return;  // a clean end of the last stream
      }
      leftover.push_back(static_cast<char>(c));
    }
    OpenStream(leftover);
  }

  FilePtr file_;
  std::string path_;
  BZFILE* stream_ = nullptr;
};

}  // namespace

TokenReader::TokenReader(const std::string& path)
    : path_(path), buffer_(kBufferSize) {
  FilePtr file(std::fopen(path.c_str(), "rb"), &std::fclose);
  if (!file) {
    throw InputError(path + ": cannot open: " + std::strerror(errno));
  }
  // fopen succeeds on a directory; say so instead of a confusing read error.
  struct stat info;
  if (fstat(fileno(file.get()), &info) == 0 && S_ISDIR(info.st_mode)) {
    throw InputError(path + ": cannot open: " + std::strerror(EISDIR));
  }
  // Sniff the magic without seeking, so that pipes work too.
  char magic[3];
  const size_t n = std::fread(magic, 1, sizeof(magic), file.get());
  if (n < sizeof(magic) && std::ferror(file.get())) {
    ThrowReadError(path, errno);
  }
  const std::string sniffed(magic, n);
  if (sniffed == "BZh") {
    source_ = std::make_unique<Bzip2Source>(std::move(file), path, sniffed);
  } else {
    std::copy(sniffed.begin(), sniffed.end(), buffer_.begin());
    end_ = sniffed.size();
    source_ = std::make_unique<PlainSource>(std::move(file), path);
  }
}

TokenReader::~TokenReader() = default;

bool TokenReader::Next(std::string_view* token) {
  while (true) {
    while (pos_ < end_ && IsSpace(buffer_[pos_])) {
      if (buffer_[pos_] == '\n') ++line_;
      ++pos_;
    }
    if (pos_ < end_) break;
    if (!Refill()) return false;
  }
  size_t stop = pos_;
  while (true) {
    while (stop < end_ && !IsSpace(buffer_[stop])) ++stop;
    if (stop < end_ || exhausted_) break;
    // The token may continue in the next chunk; Refill keeps its start.
    const size_t scanned = stop - pos_;
    const bool more = Refill();
    stop = pos_ + scanned;
    if (!more) break;
  }
  *token = std::string_view(buffer_.data() + pos_, stop - pos_);
  token_line_ = line_;
  pos_ = stop;
  return true;
}

bool TokenReader::Refill() {
  if (exhausted_) return false;
  const size_t tail = end_ - pos_;
  if (tail == buffer_.size()) {
    throw InputError(path_ + ":" + std::to_string(line_) +
                     ": token longer than " + std::to_string(kBufferSize) +
                     " bytes");
  }
  std::memmove(buffer_.data(), buffer_.data() + pos_, tail);
  pos_ = 0;
  end_ = tail;
  const size_t n = source_->Read(buffer_.data() + end_, buffer_.size() - end_);
  if (n == 0) {
    exhausted_ = true;
    return false;
  }
  end_ += n;
  return true;
}

}  // namespace vantage::io_internal
