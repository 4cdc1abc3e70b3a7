// Helpers shared by the transport tests: wall-clock time for the pty tests (real file
// descriptors), reading an exact number of bytes, and serial settings for a pty's slave side.
#pragma once

#include <algorithm>
#include <array>
#include <chrono>
#include <cstddef>
#include <cstdint>
#include <span>
#include <vector>

#include "rig/transport/byte_stream.hpp"
#include "rig/transport/pty_pair.hpp"
#include "rig/transport/rig_clock.hpp"
#include "rig/transport/serial_stream.hpp"

namespace imurig::rig::test {

/// Scaled wall time at 1× while alive (ptys are real descriptors), virtual time again after.
struct WallTime {
  WallTime() { set_time_mode(TimeMode::kScaledWall, 1.0); }
  ~WallTime() { set_time_mode(TimeMode::kVirtual); }
  WallTime(const WallTime&) = delete;
  WallTime& operator=(const WallTime&) = delete;
};

/// Reads until `n` bytes arrived or one read waits longer than `per_read` (then fewer).
inline std::vector<std::uint8_t> read_exactly(EventLoop& loop, ByteStream& stream, std::size_t n,
                                              RigClock::duration per_read) {
  std::vector<std::uint8_t> got;
  std::array<std::uint8_t, 512> buffer{};
  while (got.size() < n) {
    const std::size_t want = std::min(buffer.size(), n - got.size());
    const auto r = read_some(loop, stream, std::span(buffer.data(), want), per_read);
    if (r.error) break;
    got.insert(got.end(), buffer.begin(), buffer.begin() + static_cast<std::ptrdiff_t>(r.bytes));
  }
  return got;
}

/// Serial settings that open the pty's slave side by path.
inline SerialSettings settings_for(const PtyPair& pty) {
  SerialSettings s;
  s.path = pty.slave_path();
  return s;
}

}  // namespace imurig::rig::test
