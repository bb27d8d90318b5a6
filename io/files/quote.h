// Shows an untrusted token inside a one-line error message. Private to io/.
#pragma once

#include <string>
#include <string_view>

namespace vantage::io_internal {

// Quoted, with non-printable bytes as \xNN and long tokens shortened, so a
// binary file read as text still yields a readable single line.
inline std::string QuoteForMessage(std::string_view token) {
  constexpr size_t kMaxShown = 40;
  static const char kHex[] = "0123456789abcdef";
  std::string out = "'";
  for (size_t i = 0; i < token.size() && i < kMaxShown; ++i) {
    const unsigned char c = static_cast<unsigned char>(token[i]);
    if (c >= 0x20 && c < 0x7f) {
      out += static_cast<char>(c);
    } else {
      out += "\\x";
      out += kHex[c >> 4];
      out += kHex[c & 15];
    }
  }
  if (token.size() > kMaxShown) out += "...";
  return out + "'";
}

}  // namespace vantage::io_internal
