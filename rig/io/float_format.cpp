#include "rig/io/float_format.hpp"

#include <charconv>
#include <system_error>

namespace imurig::io {

void append_shortest(std::string& out, double value) {
  char buffer[kShortestMaxChars];
  // to_chars(first, last, double) without a format is the shortest round-trip form (C++17
  // [charconv.to.chars]); it cannot fail with this buffer, the longest output is 24 characters.
  const std::to_chars_result result = std::to_chars(buffer, buffer + kShortestMaxChars, value);
  out.append(buffer, result.ptr);
}

std::string format_shortest(double value) {
  std::string text;
  append_shortest(text, value);
  return text;
}

}  // namespace imurig::io
