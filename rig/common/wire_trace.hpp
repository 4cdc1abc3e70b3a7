// The wire trace (`rig … --trace FILE`): every Zaber line and every module frame that crosses a
// port, as JSON lines, for the bench when a turntable or module misbehaves:
//   {"t_rig_s": 12.5, "wall": "2026-12-18T17:31:02.123Z", "device": "zaber", "port": "...",
//    "dir": "tx", "type": "move rel", "text": "/1 1 07 move rel 1000:4C", "hex": "2f31..."}
// `t_rig_s` is the rig clock (virtual time in a simulated run, so a trace lines up with the
// campaign's event log); `dir` is "tx" (host → device) or "rx"; `type` is the Zaber command
// word(s) or the module message type; `text` the Zaber line without its terminator (Zaber only).
// Process-wide: the drivers call record() wherever they write or read; it costs one branch when
// no trace is open. With --log-level trace every record is also logged to stderr.
#pragma once

#include <cstdint>
#include <filesystem>
#include <span>
#include <string_view>

namespace imurig::trace {

enum class Direction { kTx, kRx };

struct WireRecord {
  std::string_view device;  // "zaber", "module"
  std::string_view port;    // as the transport describes it
  Direction direction = Direction::kTx;
  std::string_view type;  // decoded message type
  std::string_view text;  // Zaber: the line; module: empty
  std::span<const std::uint8_t> raw;
  double t_rig_s = 0.0;
};

/// Opens (creates or truncates: a trace is a file the user names) `path` for the records. Throws
/// std::runtime_error naming the file when it cannot be opened.
void open(const std::filesystem::path& path);
/// Flushes and closes the trace (also at exit).
void close();
/// True when records go anywhere (a file is open or the log level is trace).
bool active();
/// Appends one record (thread-safe). No-op when !active().
void record(const WireRecord& r);
/// Records written so far.
std::uint64_t records_written();

}  // namespace imurig::trace
