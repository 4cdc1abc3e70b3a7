// The module's memory of its last answers to state-changing requests (PROTOCOL.md §4.2): a
// request that arrives again with the same request id and type is answered with the very same
// frame bytes, without executing it again, so retried start/stop/delete/time-sync/configure are
// safe. Read-only requests are not cached (they are re-executed). Freestanding, fixed size.
#pragma once

#include <array>
#include <cstddef>
#include <cstdint>
#include <span>

#include "firmware-protocol/frame.hpp"

namespace imurig::fw {

/// Entries kept (the last four state-changing requests) and the largest frame cached: every
/// version-1 answer to a state-changing request (≤ 50 payload bytes) fits.
inline constexpr std::size_t kResponseCacheDepth = 4;
inline constexpr std::size_t kMaxCachedFrameSize = max_encoded_frame_size(64);

class ResponseCache {
 public:
  /// The cached frame for (type, request_id), or an empty span.
  std::span<const std::uint8_t> find(MessageType request_type, std::uint16_t request_id) const;

  /// Remembers the encoded answer frame, replacing the oldest entry (and any entry with the same
  /// id and type). Frames longer than kMaxCachedFrameSize are not cached (returns false).
  bool store(MessageType request_type, std::uint16_t request_id,
             std::span<const std::uint8_t> frame);

  /// Forgets everything (module reset: the cache lives in RAM only).
  void clear();

 private:
  struct Entry {
    bool used = false;
    MessageType type = MessageType::kErrorResponse;
    std::uint16_t request_id = 0;
    std::uint16_t size = 0;
    std::array<std::uint8_t, kMaxCachedFrameSize> frame{};
  };
  std::array<Entry, kResponseCacheDepth> entries_{};
  std::size_t next_ = 0;  // slot replaced next (oldest)
};

}  // namespace imurig::fw
