#include "io/files/output_file.h"

#include <bzlib.h>

#include <algorithm>
#include <cerrno>
#include <climits>
#include <cstring>

#include "pipeline/base/error.h"

namespace vantage::io_internal {

OutputFile::OutputFile(const std::string& path, Compression compression)
    : path_(path), tmp_path_(path + ".tmp") {
  file_ = std::fopen(tmp_path_.c_str(), "wb");
  if (file_ == nullptr) {
    throw IoError(path_ + ": cannot create " + tmp_path_ + ": " +
                  std::strerror(errno));
  }
  if (compression == Compression::kBzip2) {
    int error = BZ_OK;
    bz_ = BZ2_bzWriteOpen(&error, file_, /*blockSize100k=*/9, /*verbosity=*/0,
                          /*workFactor=*/0);
    if (error != BZ_OK) {
      bz_ = nullptr;
      Fail("cannot start bzip2 compression");
    }
  }
}

OutputFile::~OutputFile() {
  if (committed_) return;
  Close(/*abandon=*/true);
  std::remove(tmp_path_.c_str());
}

void OutputFile::Write(std::string_view bytes) {
  if (bz_ != nullptr) {
    while (!bytes.empty()) {
      const int n = static_cast<int>(std::min<size_t>(bytes.size(), INT_MAX));
      int error = BZ_OK;
      BZ2_bzWrite(&error, bz_, const_cast<char*>(bytes.data()), n);
      if (error != BZ_OK)
        Fail(std::string("write failed: ") + std::strerror(errno));
      bytes.remove_prefix(n);
    }
  } else if (!bytes.empty() && std::fwrite(bytes.data(), 1, bytes.size(),
                                           file_) != bytes.size()) {
    Fail(std::string("write failed: ") + std::strerror(errno));
  }
}

void OutputFile::Commit() {
  errno = 0;
  if (!Close(/*abandon=*/false)) {
    Fail(std::string("write failed: ") +
         (errno != 0 ? std::strerror(errno) : "bzip2 error"));
  }
  if (std::rename(tmp_path_.c_str(), path_.c_str()) != 0) {
    Fail("cannot rename " + tmp_path_ + ": " + std::strerror(errno));
  }
  committed_ = true;
}

bool OutputFile::Close(bool abandon) {
  bool ok = true;
  if (bz_ != nullptr) {
    int error = BZ_OK;
    BZ2_bzWriteClose(&error, bz_, abandon ? 1 : 0, nullptr, nullptr);
    bz_ = nullptr;
    ok = error == BZ_OK;
  }
  if (file_ != nullptr) {
    // fclose reports errors of the final flush, e.g. a full disk.
    ok = std::fclose(file_) == 0 && ok;
    file_ = nullptr;
  }
  return ok;
}

void OutputFile::Fail(const std::string& problem) {
  // The destructor does not run for a throwing constructor: clean up here.
  Close(/*abandon=*/true);
  std::remove(tmp_path_.c_str());
  throw IoError(path_ + ": " + problem);
}

}  // namespace vantage::io_internal
