// A text file read line by line with line numbers, and the strictly parsed
// whitespace-separated fields of one line; every problem is an InputError
// "FILE:LINE: problem". For line-structured formats (COLMAP's text model).
// Private to io/.
#pragma once

#include <cerrno>
#include <charconv>
#include <cmath>
#include <cstdint>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <string>
#include <string_view>
#include <system_error>
#include <utility>

#include "io/files/quote.h"
#include "pipeline/base/error.h"

namespace vantage::io_internal {

// The lines of one text file, numbered from 1.
class LineReader {
 public:
  explicit LineReader(std::string path) : path_(std::move(path)) {
    std::error_code ec;
    if (std::filesystem::is_directory(path_, ec)) {
      throw InputError(path_ + ": cannot open: " + std::strerror(EISDIR));
    }
    errno = 0;
    in_.open(path_, std::ios::binary);
    if (!in_) {
      throw InputError(path_ + ": cannot open: " +
                       (errno ? std::strerror(errno) : "unreadable"));
    }
  }

  // The next physical line without its line break; false at the end.
  bool Next(std::string* line) {
    if (!std::getline(in_, *line)) {
      if (in_.bad()) throw InputError(path_ + ": read error");
      return false;
    }
    ++line_number_;
    if (!line->empty() && line->back() == '\r') line->pop_back();
    return true;
  }

  // The next line that is neither blank nor a '#' comment.
  bool NextData(std::string* line) {
    while (Next(line)) {
      const size_t first = line->find_first_not_of(" \t");
      if (first != std::string::npos && (*line)[first] != '#') return true;
    }
    return false;
  }

  [[noreturn]] void Fail(const std::string& problem) const {
    throw InputError(path_ + ":" + std::to_string(line_number_) + ": " +
                     problem);
  }
  int64_t line_number() const { return line_number_; }

 private:
  std::string path_;
  std::ifstream in_;
  int64_t line_number_ = 0;
};

// Whitespace-separated fields of one line, parsed strictly.
class Fields {
 public:
  Fields(std::string_view line, const LineReader& reader)
      : line_(line), reader_(reader) {
    Skip();
  }

  bool Done() const { return pos_ >= line_.size(); }

  std::string_view Word(const char* what) {
    if (Done()) reader_.Fail(std::string("missing ") + what);
    const size_t start = pos_;
    while (pos_ < line_.size() && !IsBlank(line_[pos_])) ++pos_;
    const std::string_view word = line_.substr(start, pos_ - start);
    Skip();
    return word;
  }

  // Everything left on the line, trailing blanks removed (image names may
  // hold spaces).
  std::string_view Rest(const char* what) {
    if (Done()) reader_.Fail(std::string("missing ") + what);
    size_t end = line_.size();
    while (end > pos_ && IsBlank(line_[end - 1])) --end;
    const std::string_view rest = line_.substr(pos_, end - pos_);
    pos_ = line_.size();
    return rest;
  }

  double Number(const char* what) {
    const std::string_view word = Word(what);
    double value = 0;
    const auto [ptr, ec] =
        std::from_chars(word.data(), word.data() + word.size(), value);
    if (ec != std::errc() || ptr != word.data() + word.size() ||
        !std::isfinite(value)) {
      Bad(what, word);
    }
    return value;
  }

  // An integer in [min, max].
  int64_t Integer(const char* what, int64_t min, int64_t max) {
    const std::string_view word = Word(what);
    int64_t value = 0;
    const auto [ptr, ec] =
        std::from_chars(word.data(), word.data() + word.size(), value);
    if (ec != std::errc() || ptr != word.data() + word.size() || value < min ||
        value > max) {
      Bad(what, word);
    }
    return value;
  }

  uint64_t Unsigned(const char* what) {
    const std::string_view word = Word(what);
    uint64_t value = 0;
    const auto [ptr, ec] =
        std::from_chars(word.data(), word.data() + word.size(), value);
    if (ec != std::errc() || ptr != word.data() + word.size()) Bad(what, word);
    return value;
  }

 private:
  static bool IsBlank(char c) { return c == ' ' || c == '\t'; }
  void Skip() {
    while (pos_ < line_.size() && IsBlank(line_[pos_])) ++pos_;
  }
  [[noreturn]] void Bad(const char* what, std::string_view word) const {
    reader_.Fail(std::string("bad ") + what + " " + QuoteForMessage(word));
  }

  std::string_view line_;
  const LineReader& reader_;
  size_t pos_ = 0;
};

}  // namespace vantage::io_internal
