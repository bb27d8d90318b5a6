// Streams a text file, plain or bzip2-compressed, as whitespace-separated
// tokens with their 1-based physical line numbers. Private to io/.
#pragma once

#include <cstdint>
#include <memory>
#include <string>
#include <string_view>
#include <vector>

namespace vantage::io_internal {

class TokenReader {
 public:
  // Opens `path`; bzip2 is recognised by its "BZh" magic, not the suffix.
  // Throws InputError "PATH: cannot open: <reason>".
  explicit TokenReader(const std::string& path);
  ~TokenReader();
  TokenReader(const TokenReader&) = delete;
  TokenReader& operator=(const TokenReader&) = delete;

  // The next token, or false at the end of the input. The view stays valid
  // until the next call. Throws InputError on read or decompression errors.
  bool Next(std::string_view* token);

  // Line of the token last returned (1 before the first token). After Next
  // returned false it still names the last token's line, which is where a
  // truncated file visibly ends.
  int64_t line() const { return token_line_; }
  const std::string& path() const { return path_; }

  // Source of decompressed bytes; defined in the .cc.
  class Source;

 private:
  // Moves the unconsumed tail to the front of the buffer and appends fresh
  // input after it. Returns false when the input is exhausted.
  bool Refill();

  std::string path_;
  std::unique_ptr<Source> source_;
  std::vector<char> buffer_;
  size_t pos_ = 0;  // first unconsumed byte
  size_t end_ = 0;  // one past the last valid byte
  bool exhausted_ = false;
  int64_t line_ = 1;        // line of buffer_[pos_]
  int64_t token_line_ = 1;  // line of the token last returned
};

}  // namespace vantage::io_internal
