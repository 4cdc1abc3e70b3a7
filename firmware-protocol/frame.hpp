// Wire framing of protocol version 1 (PROTOCOL.md §2): every message travels as
//
//   COBS( header ‖ payload ‖ CRC-32 ) 0x00
//
//   header (6 bytes, little endian): version u8, type u8, request id u16, payload size u16
//   CRC-32 (zlib) over header ‖ payload, little endian
//
// The header layout, the CRC and the error response are frozen for all protocol versions, so a
// peer can always tell another peer which version it speaks. Freestanding.
#pragma once

#include <cstddef>
#include <cstdint>
#include <span>

#include "firmware-protocol/cobs.hpp"
#include "firmware-protocol/message_type.hpp"

namespace imurig::fw {

inline constexpr std::uint8_t kProtocolVersion = 2;
inline constexpr std::uint8_t kFrameDelimiter = 0x00;
inline constexpr std::size_t kFrameHeaderSize = 6;
inline constexpr std::size_t kFrameCrcSize = 4;
inline constexpr std::size_t kFrameOverhead = kFrameHeaderSize + kFrameCrcSize;

/// Largest data block of a ReadBlock response (8 SD sectors) and the largest payload of any
/// frame: that block plus its 8-byte block header (offset, file size). 4 KiB blocks put a full
/// download at 99.1 % wire efficiency (PROTOCOL.md §2.4) and cost the Due ~4 KiB of its 96 KiB.
inline constexpr std::size_t kMaxBlockDataSize = 4096;
inline constexpr std::size_t kMaxPayloadSize = kMaxBlockDataSize + 8;
inline constexpr std::size_t kMaxRawFrameSize = kMaxPayloadSize + kFrameOverhead;

/// Bytes on the wire of a frame with `payload_size` payload bytes, worst case (COBS + delimiter).
constexpr std::size_t max_encoded_frame_size(std::size_t payload_size) {
  return cobs_max_encoded_size(payload_size + kFrameOverhead) + 1;
}
inline constexpr std::size_t kMaxEncodedFrameSize = max_encoded_frame_size(kMaxPayloadSize);

struct FrameHeader {
  std::uint8_t version = kProtocolVersion;
  MessageType type = MessageType::kErrorResponse;
  std::uint16_t request_id = 0;  // 0: unsolicited; requests use 1…65535 (PROTOCOL.md §4.1)
  std::uint16_t payload_size = 0;

  bool operator==(const FrameHeader&) const = default;
};

/// A received frame: header and a view of the payload inside the decoder's buffer.
struct FrameView {
  FrameHeader header;
  std::span<const std::uint8_t> payload;
};

/// Encodes one complete frame — COBS(header ‖ payload ‖ CRC) followed by the 0x00 delimiter —
/// into `out`. Returns the bytes written, or 0 if the payload exceeds kMaxPayloadSize or `out`
/// is too small (max_encoded_frame_size(payload size) always suffices).
std::size_t encode_frame(MessageType type, std::uint16_t request_id,
                         std::span<const std::uint8_t> payload, std::span<std::uint8_t> out);

/// Same, with the payload in two parts (e.g. a block header and the block data straight from the
/// storage buffer, without copying) and an explicit header: its `version` is sent as given (tests
/// forge other versions) and its `payload_size` is ignored (set from the parts).
std::size_t encode_frame(const FrameHeader& header, std::span<const std::uint8_t> payload_head,
                         std::span<const std::uint8_t> payload_tail, std::span<std::uint8_t> out);

}  // namespace imurig::fw
