#include "firmware-protocol/message_type.hpp"

namespace imurig::fw {

std::string_view to_string(MessageType t) {
  switch (t) {
    case MessageType::kIdentifyRequest:
      return "identify-request";
    case MessageType::kConfigureRequest:
      return "configure-request";
    case MessageType::kReadConfigRequest:
      return "read-config-request";
    case MessageType::kTimeSyncRequest:
      return "time-sync-request";
    case MessageType::kStartRecordingRequest:
      return "start-recording-request";
    case MessageType::kStopRecordingRequest:
      return "stop-recording-request";
    case MessageType::kStatusRequest:
      return "status-request";
    case MessageType::kListRecordingsRequest:
      return "list-recordings-request";
    case MessageType::kReadBlockRequest:
      return "read-block-request";
    case MessageType::kDeleteRecordingRequest:
      return "delete-recording-request";
    case MessageType::kStreamStartRequest:
      return "stream-start-request";
    case MessageType::kStreamStopRequest:
      return "stream-stop-request";
    case MessageType::kIdentifyResponse:
      return "identify-response";
    case MessageType::kConfigureResponse:
      return "configure-response";
    case MessageType::kReadConfigResponse:
      return "read-config-response";
    case MessageType::kTimeSyncResponse:
      return "time-sync-response";
    case MessageType::kStartRecordingResponse:
      return "start-recording-response";
    case MessageType::kStopRecordingResponse:
      return "stop-recording-response";
    case MessageType::kStatusResponse:
      return "status-response";
    case MessageType::kListRecordingsResponse:
      return "list-recordings-response";
    case MessageType::kReadBlockResponse:
      return "read-block-response";
    case MessageType::kDeleteRecordingResponse:
      return "delete-recording-response";
    case MessageType::kStreamStartResponse:
      return "stream-start-response";
    case MessageType::kStreamStopResponse:
      return "stream-stop-response";
    case MessageType::kStreamSamples:
      return "stream-samples";
    case MessageType::kErrorResponse:
      return "error-response";
  }
  return "unknown";
}

}  // namespace imurig::fw
