// The module's memory of its last answers to state-changing requests (PROTOCOL.md §4.2): a
// request that arrives again with the same type, request id and exact payload (a retry repeats
// its payload) is answered with the very same frame bytes, without executing it again, so
// retried start/stop/delete/time-sync/configure are safe. The same id with another payload is
// a new request. The module forgets every entry when a host opens a new session (Identify with
// another session nonce, §4.2), so a new host process starting again at id 1 never gets an
// older process's answers. Read-only requests are not cached (they are re-executed).
// Freestanding, fixed size.
#pragma once

#include <array>
#include <cstddef>
#include <cstdint>
#include <span>

#include "firmware-protocol/frame.hpp"

namespace imurig::fw {

/// Entries kept (the last four state-changing requests) and the largest frame cached: every
/// answer to a state-changing request (≤ 50 payload bytes) fits.
inline constexpr std::size_t kResponseCacheDepth = 4;
inline constexpr std::size_t kMaxCachedFrameSize = max_encoded_frame_size(64);

/// What identifies one request besides its type: its id and its exact payload (size and
/// CRC-32; a 32-bit check is ample for telling a retry from a different request of one host).
struct RequestKey {
  MessageType type = MessageType::kErrorResponse;
  std::uint16_t request_id = 0;
  std::uint16_t payload_size = 0;
  std::uint32_t payload_crc = 0;
  bool operator==(const RequestKey&) const = default;
};
RequestKey request_key(MessageType type, std::uint16_t request_id,
                       std::span<const std::uint8_t> payload);

class ResponseCache {
 public:
  /// The cached frame for `key`, or an empty span.
  std::span<const std::uint8_t> find(const RequestKey& key) const;

  /// Remembers the encoded answer frame, replacing the oldest entry (and any entry with the same
  /// key). Frames longer than kMaxCachedFrameSize are not cached (returns false).
  bool store(const RequestKey& key, std::span<const std::uint8_t> frame);

  /// Forgets everything (module reset: the cache lives in RAM only; a new host session).
  void clear();

 private:
  struct Entry {
    bool used = false;
    RequestKey key;
    std::uint16_t size = 0;
    std::array<std::uint8_t, kMaxCachedFrameSize> frame{};
  };
  std::array<Entry, kResponseCacheDepth> entries_{};
  std::size_t next_ = 0;  // slot replaced next (oldest)
};

}  // namespace imurig::fw
