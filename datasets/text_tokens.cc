#include "datasets/text_tokens.h"

#include <cerrno>
#include <charconv>
#include <cmath>
#include <cstring>
#include <filesystem>
#include <fstream>

#include "pipeline/base/error.h"

namespace vantage::datasets_internal {
namespace {

// Quoted and shortened, so a binary file read as text gives one clean line.
std::string Quote(const std::string& token) {
  std::string out = "'";
  for (size_t i = 0; i < token.size() && i < 40; ++i) {
    const unsigned char c = static_cast<unsigned char>(token[i]);
    out += (c >= 0x20 && c < 0x7f) ? static_cast<char>(c) : '?';
  }
  return out + (token.size() > 40 ? "...'" : "'");
}

}  // namespace

TextTokens::TextTokens(const std::string& path) : path_(path) {
  std::error_code ec;
  if (std::filesystem::is_directory(path, ec)) {
    throw InputError(path + ": cannot open: " + std::strerror(EISDIR));
  }
  errno = 0;
  std::ifstream in(path, std::ios::binary);
  if (!in) {
    throw InputError(path + ": cannot open: " +
                     (errno ? std::strerror(errno) : "unreadable"));
  }
  int line = 1;
  std::string current;
  for (char c; in.get(c);) {
    const bool blank = c == ' ' || c == '\t' || c == '\r' || c == '\n' ||
                       c == '\v' || c == '\f';
    if (!blank) {
      current += c;
      continue;
    }
    if (!current.empty()) tokens_.push_back({std::move(current), line});
    current.clear();
    if (c == '\n') ++line;
  }
  if (in.bad()) throw InputError(path + ": read error");
  if (!current.empty()) tokens_.push_back({std::move(current), line});
  last_line_ = tokens_.empty() ? 1 : tokens_.back().line;
}

std::string TextTokens::Word(const std::string& what) {
  if (Done()) Fail("missing " + what + " (file ends early)");
  last_line_ = tokens_[next_].line;
  return tokens_[next_++].text;
}

double TextTokens::Number(const std::string& what) {
  const std::string word = Word(what);
  double value = 0;
  const char* end = word.data() + word.size();
  // from_chars takes no leading '+', which some writers emit.
  const char* begin = word.data() + (word.size() > 1 && word[0] == '+');
  const auto [ptr, ec] = std::from_chars(begin, end, value);
  if (ec != std::errc() || ptr != end || !std::isfinite(value)) {
    Fail("bad " + what + " " + Quote(word) + " (expected a number)");
  }
  return value;
}

int64_t TextTokens::Integer(const std::string& what, int64_t min, int64_t max) {
  const std::string word = Word(what);
  int64_t value = 0;
  const char* end = word.data() + word.size();
  const auto [ptr, ec] = std::from_chars(word.data(), end, value);
  if (ec != std::errc() || ptr != end || value < min || value > max) {
    Fail("bad " + what + " " + Quote(word) + " (expected an integer from " +
         std::to_string(min) + " to " + std::to_string(max) + ")");
  }
  return value;
}

void TextTokens::Fail(const std::string& problem) const {
  throw InputError(path_ + ":" + std::to_string(last_line_) + ": " + problem);
}

}  // namespace vantage::datasets_internal
