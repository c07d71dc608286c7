#pragma once

// Text from a user's file (a key, a value, a path) quoted in a message: a 10 MB key must not be
// echoed whole into stderr.

#include <cstddef>
#include <string>
#include <string_view>

namespace satstereo {

// `text` itself when it has at most `max_chars` bytes, else its first bytes (never a UTF-8 sequence
// cut in two) and "... (N bytes)".
inline std::string Abbreviated(std::string_view text, std::size_t max_chars = 60) {
  if (text.size() <= max_chars) return std::string(text);
  std::size_t end = max_chars;
  while (end > 0 && (static_cast<unsigned char>(text[end]) & 0xC0) == 0x80) --end;  // a continuation byte
  return std::string(text.substr(0, end)) + "... (" + std::to_string(text.size()) + " bytes)";
}

}  // namespace satstereo
