// The program's diagnostic log: one line per message on stderr, filtered by level
// (`rig --log-level error|warn|info|debug|trace`, default warn). Library code reports through
// here, never with its own prints; results go to stdout and the campaign's event log, not here.
// Messages are built with fmt only when their level is enabled.
#pragma once

#include <string_view>
#include <utility>

#include <fmt/format.h>

namespace imurig::log {

enum class Level { kError = 0, kWarn, kInfo, kDebug, kTrace };

/// "error", "warn", "info", "debug", "trace".
std::string_view to_string(Level level);
/// The inverse of to_string; throws std::invalid_argument listing the levels.
Level parse_level(std::string_view text);

void set_level(Level level);
Level level();
inline bool enabled(Level l) {
  return static_cast<int>(l) <= static_cast<int>(level());
}

/// Writes "rig: <level>: <text>" to stderr (one write, so lines of threads do not interleave).
void write(Level level, std::string_view text);

template <class... Args>
void at(Level l, fmt::format_string<Args...> format, Args&&... args) {
  if (enabled(l)) write(l, fmt::format(format, std::forward<Args>(args)...));
}
template <class... Args>
void warn(fmt::format_string<Args...> format, Args&&... args) {
  at(Level::kWarn, format, std::forward<Args>(args)...);
}
template <class... Args>
void info(fmt::format_string<Args...> format, Args&&... args) {
  at(Level::kInfo, format, std::forward<Args>(args)...);
}
template <class... Args>
void debug(fmt::format_string<Args...> format, Args&&... args) {
  at(Level::kDebug, format, std::forward<Args>(args)...);
}
template <class... Args>
void trace(fmt::format_string<Args...> format, Args&&... args) {
  at(Level::kTrace, format, std::forward<Args>(args)...);
}

}  // namespace imurig::log
