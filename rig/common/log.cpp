#include "rig/common/log.hpp"

#include <unistd.h>

#include <array>
#include <atomic>
#include <stdexcept>
#include <string>

namespace imurig::log {

namespace {

constexpr std::array<std::string_view, 5> kLevelNames = {"error", "warn", "info", "debug", "trace"};
std::atomic<Level> g_level{Level::kWarn};

}  // namespace

std::string_view to_string(Level l) {
  return kLevelNames[static_cast<std::size_t>(l)];
}

Level parse_level(std::string_view text) {
  for (std::size_t i = 0; i < kLevelNames.size(); ++i) {
    if (kLevelNames[i] == text) return static_cast<Level>(i);
  }
  throw std::invalid_argument("log level '" + std::string(text) +
                              "': expected error, warn, info, debug or trace");
}

void set_level(Level l) {
  g_level.store(l, std::memory_order_relaxed);
}

Level level() {
  return g_level.load(std::memory_order_relaxed);
}

void write(Level l, std::string_view text) {
  std::string line = "rig: ";
  line += to_string(l);
  line += ": ";
  line += text;
  line += '\n';
  // One write(2): lines from the engine's threads never interleave mid-line.
  std::size_t done = 0;
  while (done < line.size()) {
    const ssize_t n = ::write(STDERR_FILENO, line.data() + done, line.size() - done);
    if (n <= 0) return;  // stderr closed: a log line is not worth failing the command for
    done += static_cast<std::size_t>(n);
  }
}

}  // namespace imurig::log
