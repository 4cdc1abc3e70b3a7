#include "firmware-protocol/messages.hpp"

namespace imurig::fw {

bool is_valid_recording_name(std::string_view name) {
  if (name.empty() || name.size() > kMaxNameLength || name.front() == '.') return false;
  for (char c : name) {
    const bool ok = (c >= 'A' && c <= 'Z') || (c >= 'a' && c <= 'z') || (c >= '0' && c <= '9') ||
                    c == '.' || c == '_' || c == '-';
    if (!ok) return false;
  }
  return true;
}

std::string_view to_string(ErrorCode code) {
  switch (code) {
    case ErrorCode::kNone:
      return "none";
    case ErrorCode::kUnknownType:
      return "unknown message type";
    case ErrorCode::kUnsupportedVersion:
      return "unsupported protocol version";
    case ErrorCode::kBadPayload:
      return "bad payload";
    case ErrorCode::kInvalidArgument:
      return "invalid argument";
    case ErrorCode::kBusy:
      return "busy";
    case ErrorCode::kRecordingInProgress:
      return "recording in progress";
    case ErrorCode::kNotFound:
      return "not found";
    case ErrorCode::kAlreadyExists:
      return "already exists";
    case ErrorCode::kStorageError:
      return "storage error";
    case ErrorCode::kStorageFull:
      return "storage full";
    case ErrorCode::kSensorError:
      return "sensor error";
    case ErrorCode::kInternal:
      return "internal error";
  }
  return "unknown error";
}

}  // namespace imurig::fw
