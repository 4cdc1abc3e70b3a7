// Shortest round-trip text for doubles: golden files and CSV output are written in the shortest
// form that parses back to the same bits (docs/development.md, "Test policy"), via std::to_chars.
#pragma once

#include <string>

namespace imurig::io {

/// Longest output of append_shortest: sign, 17 significant digits, point, exponent "e-308".
inline constexpr int kShortestMaxChars = 32;

/// Shortest decimal text that std::from_chars reads back to exactly `value` (to_chars without a
/// format: fixed or scientific, whichever is shorter). Non-finite values give "nan", "inf", "-inf".
std::string format_shortest(double value);

/// Appends format_shortest(value) to `out` without a temporary string.
void append_shortest(std::string& out, double value);

}  // namespace imurig::io
