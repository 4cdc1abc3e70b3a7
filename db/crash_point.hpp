// Named crash points (docs/development.md, "Test policy"): crash safety is tested by killing the
// process at exact, named places — inside an open transaction, after a commit, mid-download —
// instead of at random times, so every failure is reproducible. Production code calls
// crash_point("db.store_recording.before_commit") at such places; it does nothing unless the
// environment variable IMURIG_CRASH_AT names that point.
#pragma once

#include <string_view>

namespace imurig::db {

/// Name of the environment variable that arms a crash point.
inline constexpr const char* kCrashAtVariable = "IMURIG_CRASH_AT";

/// When IMURIG_CRASH_AT is "NAME" (first hit) or "NAME:N" (N-th hit, N ≥ 1, counted from the
/// moment the variable took its current value) and `name` is NAME, the process sends itself
/// SIGKILL at once: no destructors, no atexit handlers, no stdio flush, no SQLite rollback — the
/// same as a power cut for everything but the OS page cache. One line naming the point is
/// written to stderr with write(2) first, so a test log shows where the process died.
/// The variable is read at every call (tests set it in a forked child); thread-safe.
void crash_point(std::string_view name);

}  // namespace imurig::db
