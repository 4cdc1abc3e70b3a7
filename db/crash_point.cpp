#include "db/crash_point.hpp"

#include <signal.h>
#include <unistd.h>

#include <charconv>
#include <cstdlib>
#include <mutex>
#include <string>

namespace imurig::db {
namespace {

struct Armed {
  std::string spec;  // the variable's value when the counter was last reset
  long hits = 0;     // hits of the armed name since then
};

std::mutex& armed_mutex() {
  static std::mutex m;
  return m;
}

Armed& armed() {
  static Armed a;
  return a;
}

[[noreturn]] void die(std::string_view name) {
  std::string line = "imurig: crash point ";
  line.append(name);
  line += " hit: SIGKILL\n";
  // write(2), not std::cerr: nothing buffered, nothing flushed on the way out.
  [[maybe_unused]] const ssize_t ignored = ::write(STDERR_FILENO, line.data(), line.size());
  ::kill(::getpid(), SIGKILL);
  // SIGKILL cannot be caught or blocked; this is only reached if kill() itself failed.
  std::_Exit(137);
}

}  // namespace

void crash_point(std::string_view name) {
  const char* raw = std::getenv(kCrashAtVariable);
  if (raw == nullptr || *raw == '\0') return;
  const std::string_view spec(raw);

  std::string_view target = spec;
  long wanted = 1;
  if (const auto colon = spec.rfind(':'); colon != std::string_view::npos) {
    const std::string_view count = spec.substr(colon + 1);
    long n = 0;
    const auto [end, ec] = std::from_chars(count.data(), count.data() + count.size(), n);
    if (ec == std::errc() && end == count.data() + count.size() && n >= 1) {
      target = spec.substr(0, colon);
      wanted = n;
    }
  }
  if (target != name) return;

  const std::lock_guard lock(armed_mutex());
  Armed& a = armed();
  if (a.spec != spec) {
    a.spec = spec;
    a.hits = 0;
  }
  if (++a.hits == wanted) die(name);
}

}  // namespace imurig::db
