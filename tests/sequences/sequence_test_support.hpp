// Helpers shared by the sequence tests: shipped files, expected places in a text.
#pragma once

#include <filesystem>
#include <string>
#include <string_view>

#include "sequences/source_pos.hpp"

namespace imurig::seq::test {

inline std::filesystem::path shipped(std::string_view name) {
  return std::filesystem::path(IMURIG_SEQUENCES_DIR) / std::string(name);
}

/// 1-based line and column of the first occurrence of `needle` in `text` (toml++ counts columns
/// in code points; the test texts are ASCII before the needle).
inline SourcePos find_pos(std::string_view text, std::string_view needle) {
  const std::size_t at = text.find(needle);
  if (at == std::string_view::npos) return {};
  SourcePos pos{1, 1};
  for (std::size_t i = 0; i < at; ++i) {
    if (text[i] == '\n') {
      ++pos.line;
      pos.column = 1;
    } else {
      ++pos.column;
    }
  }
  return pos;
}

}  // namespace imurig::seq::test
