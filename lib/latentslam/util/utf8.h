// Text read from files: whether it is well-formed UTF-8 (RFC 3629: no overlong forms, no UTF-16
// surrogates, nothing above U+10FFFF; names read from flights and models end up in JSON outputs,
// and a JSON writer refuses anything else, so they are checked where they are read), and how an
// error message quotes it.
#pragma once

#include <cctype>
#include <string>
#include <string_view>

namespace lslam {

inline bool IsValidUtf8(std::string_view s) {
  size_t i = 0;
  while (i < s.size()) {
    const auto c = static_cast<unsigned char>(s[i]);
    size_t extra = 0;
    unsigned min = 0, code = 0;
    if (c < 0x80) {
      ++i;
      continue;
    } else if ((c & 0xE0) == 0xC0) {
      extra = 1, min = 0x80, code = c & 0x1F;
    } else if ((c & 0xF0) == 0xE0) {
      extra = 2, min = 0x800, code = c & 0x0F;
    } else if ((c & 0xF8) == 0xF0) {
      extra = 3, min = 0x10000, code = c & 0x07;
    } else {
      return false;
    }
    if (s.size() - i <= extra) return false;  // truncated sequence
    for (size_t k = 1; k <= extra; ++k) {
      const auto b = static_cast<unsigned char>(s[i + k]);
      if ((b & 0xC0) != 0x80) return false;
      code = (code << 6) | (b & 0x3F);
    }
    if (code < min || code > 0x10FFFF || (code >= 0xD800 && code <= 0xDFFF)) return false;
    i += extra + 1;
  }
  return true;
}

// `text` as an error message may quote it: printable ASCII only ('?' for any other byte), at
// most `max` characters then "...". A damaged or binary file must not put raw bytes on stderr.
inline std::string Printable(std::string_view text, size_t max = 40) {
  std::string out;
  for (const char c : text.substr(0, max)) out += std::isprint(static_cast<unsigned char>(c)) ? c : '?';
  return text.size() > max ? out + "..." : out;
}

}  // namespace lslam
