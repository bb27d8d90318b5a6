// The whitespace-separated tokens of a small text file with their line
// numbers, and strict number parsing with "FILE:LINE: problem" errors.
// Private to datasets/.
#pragma once

#include <cstdint>
#include <string>
#include <vector>

namespace vantage::datasets_internal {

class TextTokens {
 public:
  // Reads the whole file. Throws InputError "PATH: cannot open: reason".
  explicit TextTokens(const std::string& path);

  bool Done() const { return next_ >= tokens_.size(); }
  size_t Remaining() const { return tokens_.size() - next_; }

  // The next token; InputError "PATH:LINE: missing WHAT" at the end.
  std::string Word(const std::string& what);
  // A finite number; InputError for anything else.
  double Number(const std::string& what);
  // An integer in [min, max].
  int64_t Integer(const std::string& what, int64_t min, int64_t max);

  // InputError "PATH:LINE: problem" at the token last read (or the last
  // line of the file at the end).
  [[noreturn]] void Fail(const std::string& problem) const;
  const std::string& path() const { return path_; }

 private:
  struct Token {
    std::string text;
    int line = 0;
  };
  std::string path_;
  std::vector<Token> tokens_;
  size_t next_ = 0;
  int last_line_ = 1;
};

}  // namespace vantage::datasets_internal
