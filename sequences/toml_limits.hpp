// Size and depth limits of the TOML files rig reads (sequence files, rig configurations),
// checked before toml++ sees a byte (docs/robustness.md). toml++ parses nested inline tables,
// arrays and dotted keys recursively: a file nested 50,000 deep overflows the stack inside it,
// and reading /dev/zero as a sequence file never ends. So:
//  - a file must be a regular file (not a directory, device, FIFO or socket) of at most
//    kMaxTomlFileBytes bytes;
//  - its nesting — the table header's segments ([a.b.c] is 3) plus the segments of a dotted key
//    plus the depth of the arrays and inline tables around a value — is at most kMaxTomlNesting.
// Real campaign files nest 4 deep and are a few kilobytes.
#pragma once

#include <cstddef>
#include <filesystem>
#include <string>
#include <string_view>

namespace imurig::seq {

inline constexpr std::size_t kMaxTomlFileBytes = 1024 * 1024;  // 1 MiB
inline constexpr std::size_t kMaxTomlNesting = 32;

/// The file whole. Throws ParseError (no line) naming the path when it is missing, not a regular
/// file, larger than kMaxTomlFileBytes, or cannot be read.
std::string read_toml_file(const std::filesystem::path& path);

/// Throws ParseError at the first place where `text` exceeds kMaxTomlFileBytes or
/// kMaxTomlNesting (strings and comments are skipped; nothing else of TOML is checked).
void check_toml_limits(std::string_view text, const std::string& file);

}  // namespace imurig::seq
