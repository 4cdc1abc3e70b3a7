// Streaming frame decoder (PROTOCOL.md §2.3): bytes arrive one by one or in any split; COBS is
// undone on the fly into a caller-sized buffer, and every frame ends at a 0x00 delimiter. Garbage
// costs at most the frame it touches: after any error the decoder drops bytes up to the next 0x00
// and starts afresh. Errors are returned as values, never thrown. No global state (no link-time
// hooks, no buffers at file scope): one host process runs as many decoders as it has links, e.g. a
// real and a simulated device side by side. Freestanding.
#pragma once

#include <array>
#include <cstddef>
#include <cstdint>
#include <span>

#include "firmware-protocol/frame.hpp"

namespace imurig::fw {

enum class FrameStatus : std::uint8_t {
  kNeedMore = 0,        // no frame completed yet
  kFrame,               // frame() holds a valid frame of kProtocolVersion until the next push
  kCobsError,           // malformed COBS: a code byte announced more bytes than came
  kTooShort,            // fewer bytes than header + CRC
  kTooLong,             // payload size over kMaxPayloadSize or the decoder's buffer
  kLengthMismatch,      // header payload size disagrees with the received byte count
  kCrcMismatch,         // CRC-32 over header ‖ payload does not match
  kUnsupportedVersion,  // CRC good, version ≠ kProtocolVersion: frame().header is valid so the
                        // receiver can answer ErrorCode::kUnsupportedVersion
};

struct FrameDecoderStats {
  std::uint32_t frames = 0;  // kFrame results
  std::uint32_t cobs_errors = 0;
  std::uint32_t too_short = 0;
  std::uint32_t too_long = 0;
  std::uint32_t length_mismatches = 0;
  std::uint32_t crc_errors = 0;
  std::uint32_t version_errors = 0;
  std::uint32_t discarded_bytes = 0;  // bytes of frames that did not decode
};

class FrameDecoder {
 public:
  /// `buffer` receives the decoded frame (header ‖ payload ‖ CRC); it must outlive the decoder
  /// and hold at least kFrameOverhead bytes. kMaxRawFrameSize accepts every frame; a module may
  /// use less (its requests are small) and then reports longer frames as kTooLong.
  explicit FrameDecoder(std::span<std::uint8_t> buffer);

  FrameDecoder(const FrameDecoder&) = delete;
  FrameDecoder& operator=(const FrameDecoder&) = delete;

  /// Feeds one byte.
  FrameStatus push(std::uint8_t byte);

  struct FeedResult {
    FrameStatus status;    // kNeedMore if every byte was consumed without an event
    std::size_t consumed;  // bytes used; call again with the rest after handling the event
  };
  /// Feeds bytes up to and including the first one that produces an event (a frame or an error).
  FeedResult feed(std::span<const std::uint8_t> bytes);

  /// The last frame; valid after kFrame (and the header after kUnsupportedVersion) until the
  /// next push/feed.
  const FrameView& frame() const { return frame_; }
  const FrameDecoderStats& stats() const { return stats_; }

  /// Drops any partial frame (e.g. after a reconnect).
  void reset();

 private:
  FrameStatus fail(FrameStatus status, std::uint32_t wire_bytes);
  FrameStatus end_of_frame();
  FrameStatus append(std::uint8_t byte);

  std::span<std::uint8_t> buffer_;
  std::size_t size_ = 0;         // decoded bytes of the current frame
  std::size_t limit_ = 0;        // decoded size the header announces (0 until known)
  std::uint32_t raw_bytes_ = 0;  // wire bytes of the current frame (for discarded_bytes)
  std::uint8_t remaining_ = 0;   // data bytes left in the current COBS block
  bool zero_pending_ = false;    // a 0x00 precedes the next block (previous code < 0xFF)
  bool skipping_ = false;        // after an error: drop bytes up to the next delimiter
  FrameView frame_{};
  FrameDecoderStats stats_{};
};

/// A decoder that owns its buffer: N bytes of decoded frame (default: any frame of the protocol).
template <std::size_t N = kMaxRawFrameSize>
class StaticFrameDecoder {
 public:
  StaticFrameDecoder() : decoder_(storage_) {}

  FrameDecoder& operator*() { return decoder_; }
  FrameDecoder* operator->() { return &decoder_; }
  const FrameDecoder* operator->() const { return &decoder_; }

 private:
  std::array<std::uint8_t, N> storage_{};
  FrameDecoder decoder_;
};

}  // namespace imurig::fw
