// Payload codecs for every message of messages.hpp, and typed frame helpers on top of frame.hpp.
// Encoding validates too: a message that would not decode (bad name, config out of range,
// oversized view) is refused, so decode(encode(m)) == m for every message that encodes.
// Payloads are exact: trailing bytes are an error (PROTOCOL.md §6: additions bump the version).
// Freestanding: the encode_message scratch buffer lives on the stack (M::kMaxPayloadSize bytes;
// the module sends data blocks with encode_read_block_frame, which copies nothing).
#pragma once

#include <array>
#include <cstddef>
#include <cstdint>
#include <optional>
#include <span>

#include "firmware-protocol/frame.hpp"
#include "firmware-protocol/messages.hpp"

namespace imurig::fw {

enum class DecodeStatus : std::uint8_t {
  kOk = 0,
  kTruncated,      // payload ends inside a field
  kTrailingBytes,  // bytes left after the last field
  kInvalidValue,   // a field holds a value version 1 does not define (enum, name, range)
  kWrongType,      // decode_message: the frame is of another type
};

/// The error a module answers a request with that did not decode.
constexpr ErrorCode to_error_code(DecodeStatus s) {
  return s == DecodeStatus::kInvalidValue ? ErrorCode::kInvalidArgument : ErrorCode::kBadPayload;
}

// Encode: the payload size, or nullopt if the message is invalid or `out` too small.
// Decode: kOk and `out` filled, or why not (`out` is then unspecified).
#define IMURIG_FW_DECLARE_CODEC(M)                                                      \
  std::optional<std::size_t> encode_payload(const M& msg, std::span<std::uint8_t> out); \
  DecodeStatus decode_payload(std::span<const std::uint8_t> in, M& out);
IMURIG_FW_DECLARE_CODEC(IdentifyRequest)
IMURIG_FW_DECLARE_CODEC(IdentifyResponse)
IMURIG_FW_DECLARE_CODEC(ConfigureRequest)
IMURIG_FW_DECLARE_CODEC(ConfigureResponse)
IMURIG_FW_DECLARE_CODEC(ReadConfigRequest)
IMURIG_FW_DECLARE_CODEC(ReadConfigResponse)
IMURIG_FW_DECLARE_CODEC(TimeSyncRequest)
IMURIG_FW_DECLARE_CODEC(TimeSyncResponse)
IMURIG_FW_DECLARE_CODEC(StartRecordingRequest)
IMURIG_FW_DECLARE_CODEC(StartRecordingResponse)
IMURIG_FW_DECLARE_CODEC(StopRecordingRequest)
IMURIG_FW_DECLARE_CODEC(StopRecordingResponse)
IMURIG_FW_DECLARE_CODEC(StatusRequest)
IMURIG_FW_DECLARE_CODEC(StatusResponse)
IMURIG_FW_DECLARE_CODEC(ListRecordingsRequest)
IMURIG_FW_DECLARE_CODEC(ListRecordingsResponse)
IMURIG_FW_DECLARE_CODEC(ReadBlockRequest)
IMURIG_FW_DECLARE_CODEC(ReadBlockResponse)
IMURIG_FW_DECLARE_CODEC(DeleteRecordingRequest)
IMURIG_FW_DECLARE_CODEC(DeleteRecordingResponse)
IMURIG_FW_DECLARE_CODEC(StreamStartRequest)
IMURIG_FW_DECLARE_CODEC(StreamStartResponse)
IMURIG_FW_DECLARE_CODEC(StreamStopRequest)
IMURIG_FW_DECLARE_CODEC(StreamStopResponse)
IMURIG_FW_DECLARE_CODEC(StreamSamples)
IMURIG_FW_DECLARE_CODEC(ErrorResponse)
#undef IMURIG_FW_DECLARE_CODEC

/// Encodes `msg` as a complete wire frame (COBS + delimiter) into `out`: the bytes written, or 0
/// if the message is invalid or `out` is too small (max_encoded_frame_size(M::kMaxPayloadSize)
/// always suffices).
template <class M>
std::size_t encode_message(const M& msg, std::uint16_t request_id, std::span<std::uint8_t> out) {
  std::array<std::uint8_t, M::kMaxPayloadSize> payload{};
  const std::optional<std::size_t> n = encode_payload(msg, payload);
  if (!n) return 0;
  return encode_frame(M::kType, request_id, std::span<const std::uint8_t>(payload).first(*n), out);
}

/// Decodes a received frame as message M (kWrongType if its type is another).
template <class M>
DecodeStatus decode_message(const FrameView& frame, M& out) {
  if (frame.header.type != M::kType) return DecodeStatus::kWrongType;
  return decode_payload(frame.payload, out);
}

/// A ReadBlock response frame encoded straight from the block data (the module's storage
/// buffer): 0 if data is larger than kMaxBlockDataSize, offset + size exceeds file_size, or
/// `out` is too small.
std::size_t encode_read_block_frame(std::uint16_t request_id, std::uint32_t offset,
                                    std::uint32_t file_size, std::span<const std::uint8_t> data,
                                    std::span<std::uint8_t> out);

/// For a module that received a frame (FrameStatus kFrame or kUnsupportedVersion): the error to
/// answer if the frame is not a request it can dispatch — another protocol version, or a type
/// that is not a version-1 request — else nullopt. The answer goes out with the frame's request
/// id and kProtocolVersion in the header.
std::optional<ErrorResponse> check_request_header(const FrameHeader& header);

}  // namespace imurig::fw
