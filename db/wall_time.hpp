// Wall-clock times in the database: ISO 8601 UTC text with milliseconds,
// "2025-03-14T09:26:53.589Z". Text rather than an integer so plain sqlite3 shows it, sorts it and
// filters it (created_at >= '2025-03-01'), and SQLite's date functions read it
// (julianday(ended_at)). strftime('%Y-%m-%dT%H:%M:%fZ', 'now') in SQL produces the same form.
#pragma once

#include <chrono>
#include <functional>
#include <string>

namespace imurig::db {

using WallClock = std::function<std::chrono::system_clock::time_point()>;

/// "YYYY-MM-DDTHH:MM:SS.mmmZ" (UTC, milliseconds truncated).
std::string format_wall_time(std::chrono::system_clock::time_point time);

}  // namespace imurig::db
