// Message type codes of protocol version 1 (PROTOCOL.md §3). A request's response type is the
// request type with bit 7 set; 0xC0 is the module's unsolicited stream frame; 0xFF the error
// response, whose layout is frozen across protocol versions. Freestanding.
#pragma once

#include <cstdint>
#include <string_view>

namespace imurig::fw {

/// Every value of the byte is representable: frames with unknown types decode and get answered
/// with ErrorCode::kUnknownType (never a crash).
enum class MessageType : std::uint8_t {
  kIdentifyRequest = 0x01,
  kConfigureRequest = 0x02,
  kReadConfigRequest = 0x03,
  kTimeSyncRequest = 0x04,
  kStartRecordingRequest = 0x05,
  kStopRecordingRequest = 0x06,
  kStatusRequest = 0x07,
  kListRecordingsRequest = 0x08,
  kReadBlockRequest = 0x09,
  kDeleteRecordingRequest = 0x0A,
  kStreamStartRequest = 0x0B,
  kStreamStopRequest = 0x0C,

  kIdentifyResponse = 0x81,
  kConfigureResponse = 0x82,
  kReadConfigResponse = 0x83,
  kTimeSyncResponse = 0x84,
  kStartRecordingResponse = 0x85,
  kStopRecordingResponse = 0x86,
  kStatusResponse = 0x87,
  kListRecordingsResponse = 0x88,
  kReadBlockResponse = 0x89,  // one or more per ReadBlock request
  kDeleteRecordingResponse = 0x8A,
  kStreamStartResponse = 0x8B,
  kStreamStopResponse = 0x8C,

  kStreamSamples = 0xC0,  // module → host while streaming; request id of the StreamStart
  kErrorResponse = 0xFF,
};

inline constexpr std::uint8_t kResponseBit = 0x80;

constexpr std::uint8_t to_byte(MessageType t) {
  return static_cast<std::uint8_t>(t);
}

/// A request type that version 1 defines (what a module accepts).
constexpr bool is_request(MessageType t) {
  return to_byte(t) >= 0x01 && to_byte(t) <= 0x0C;
}

/// A module → host type that version 1 defines.
constexpr bool is_response(MessageType t) {
  return (to_byte(t) >= 0x81 && to_byte(t) <= 0x8C) || t == MessageType::kStreamSamples ||
         t == MessageType::kErrorResponse;
}

/// The success response type of a request type.
constexpr MessageType response_type(MessageType request) {
  return static_cast<MessageType>(to_byte(request) | kResponseBit);
}

/// Requests that change module state: answered from the response cache when retried with the
/// same request id (PROTOCOL.md §4.2). The others are re-executed (they only read).
constexpr bool is_state_changing(MessageType request) {
  switch (request) {
    case MessageType::kConfigureRequest:
    case MessageType::kTimeSyncRequest:
    case MessageType::kStartRecordingRequest:
    case MessageType::kStopRecordingRequest:
    case MessageType::kDeleteRecordingRequest:
    case MessageType::kStreamStartRequest:
    case MessageType::kStreamStopRequest:
      return true;
    default:
      return false;
  }
}

/// "identify", "status" …; "unknown" for types version 1 does not define.
std::string_view to_string(MessageType t);

}  // namespace imurig::fw
