// Message payloads of protocol version 1 (PROTOCOL.md §3): one struct per request and response,
// each naming its type (kType) and the largest payload it encodes to (kMaxPayloadSize).
// Payload layouts (field order, sizes, byte order) are in PROTOCOL.md and in message_codec.cpp;
// the structs hold host-order values only. Views (std::span) point into the received frame and
// are valid as long as that frame is. Freestanding.
#pragma once

#include <array>
#include <cstddef>
#include <cstdint>
#include <span>
#include <string_view>

#include "firmware-protocol/fixed_string.hpp"
#include "firmware-protocol/frame.hpp"
#include "firmware-protocol/message_type.hpp"
#include "firmware-protocol/sensor_config.hpp"

namespace imurig::fw {

// ---- shared field types -------------------------------------------------------------------------

/// Recording names: 1…31 characters of [A-Za-z0-9._-], not starting with '.'.
inline constexpr std::size_t kMaxNameLength = 31;
using RecordingName = FixedString<kMaxNameLength>;
bool is_valid_recording_name(std::string_view name);

/// The module's identity: the SAM3X8E's 128-bit unique identifier (or any 16 bytes the firmware
/// guarantees unique per module).
using ModuleId = std::array<std::uint8_t, 16>;

struct FirmwareVersion {
  std::uint8_t major = 0;
  std::uint8_t minor = 0;
  std::uint8_t patch = 0;
  bool operator==(const FirmwareVersion&) const = default;
};

/// Identification registers of the BNO055 as read at boot (page 0, 0x00–0x06).
struct SensorIds {
  std::uint8_t chip_id = 0;  // 0xA0
  std::uint8_t acc_id = 0;   // 0xFB
  std::uint8_t mag_id = 0;   // 0x32
  std::uint8_t gyr_id = 0;   // 0x0F
  std::uint16_t sw_revision = 0;
  std::uint8_t bootloader_version = 0;
  bool operator==(const SensorIds&) const = default;
};

enum class ErrorCode : std::uint8_t {
  kNone = 0,                 // never sent
  kUnknownType = 1,          // type not a request of the receiver's protocol version
  kUnsupportedVersion = 2,   // header version ≠ the receiver's; see supported_version
  kBadPayload = 3,           // payload size or layout wrong for the type
  kInvalidArgument = 4,      // decodes, but a value is out of range (detail: which field)
  kBusy = 5,                 // cannot now, retry later (read queue full)
  kRecordingInProgress = 6,  // conflicts with the running recording (configure, start of
                             // another, download or delete of the file being written)
  kNotFound = 7,             // no recording of that name
  kAlreadyExists = 8,        // start: a finished recording already has that name
  kStorageError = 9,         // SD card failed
  kStorageFull = 10,         // no space for a new recording
  kSensorError = 11,         // BNO055 not answering or wrong chip id
  kInternal = 12,            // firmware fault
};
std::string_view to_string(ErrorCode code);

enum class ModuleState : std::uint8_t {
  kIdle = 0,
  kRecording = 1,
};

/// RecordingInfo::flags
inline constexpr std::uint8_t kRecordingActive = 0x01;       // being written: size/CRC change
inline constexpr std::uint8_t kRecordingInterrupted = 0x02;  // never closed (power loss), recovered

/// One recording as the module lists it. crc32c is the file check value: CRC-32C of the whole file
/// (all `size_bytes` bytes; PROTOCOL.md §3.10 says why not a CRC-32).
struct RecordingInfo {
  RecordingName name;
  std::uint32_t size_bytes = 0;
  std::uint32_t imu_samples = 0;
  std::uint32_t mag_samples = 0;
  std::uint32_t crc32c = 0;
  std::uint8_t flags = 0;
  bool operator==(const RecordingInfo&) const = default;
};

// ---- requests and responses ---------------------------------------------------------------------

/// Version 2: also opens a host session (PROTOCOL.md §4.2). A non-zero `session` that differs
/// from the module's current one makes it current and forgets every cached answer; 0 only asks.
struct IdentifyRequest {
  static constexpr MessageType kType = MessageType::kIdentifyRequest;
  static constexpr std::size_t kMaxPayloadSize = 4;
  std::uint32_t session = 0;  // the host session nonce; 0: identify only
  bool operator==(const IdentifyRequest&) const = default;
};

struct IdentifyResponse {
  static constexpr MessageType kType = MessageType::kIdentifyResponse;
  static constexpr std::size_t kMaxPayloadSize = 53;
  std::uint8_t protocol_version = kProtocolVersion;
  FirmwareVersion firmware;
  ModuleId module_id{};
  SensorIds sensor;
  std::uint64_t storage_capacity_bytes = 0;
  std::uint64_t storage_free_bytes = 0;
  std::uint32_t tick_hz = 1'000'000;                 // module tick rate (µs ticks)
  std::uint16_t max_block_size = kMaxBlockDataSize;  // largest ReadBlock block it serves
  std::uint32_t session = 0;  // the module's current host session after the request (0: none)
  bool operator==(const IdentifyResponse&) const = default;
};

/// Applies a configuration (refused while recording). The response echoes what is now active.
struct ConfigureRequest {
  static constexpr MessageType kType = MessageType::kConfigureRequest;
  static constexpr std::size_t kMaxPayloadSize = kSensorConfigWireSize;
  SensorConfig config;
  bool operator==(const ConfigureRequest&) const = default;
};

struct ConfigureResponse {
  static constexpr MessageType kType = MessageType::kConfigureResponse;
  static constexpr std::size_t kMaxPayloadSize = kSensorConfigWireSize;
  SensorConfig config;
  bool operator==(const ConfigureResponse&) const = default;
};

struct ReadConfigRequest {
  static constexpr MessageType kType = MessageType::kReadConfigRequest;
  static constexpr std::size_t kMaxPayloadSize = 0;
  bool operator==(const ReadConfigRequest&) const = default;
};

struct ReadConfigResponse {
  static constexpr MessageType kType = MessageType::kReadConfigResponse;
  static constexpr std::size_t kMaxPayloadSize = kSensorConfigWireSize;
  SensorConfig config;
  bool operator==(const ReadConfigResponse&) const = default;
};

/// Time sync (PROTOCOL.md §3.5): the host stamps the request with its clock; the module answers
/// with its 64-bit µs clock at reception and at transmission. With write_marker set and a
/// recording running, the module also writes a host-sync marker (host time, rx tick) into it.
struct TimeSyncRequest {
  static constexpr MessageType kType = MessageType::kTimeSyncRequest;
  static constexpr std::size_t kMaxPayloadSize = 9;
  std::int64_t host_time_ns = 0;  // opaque to the module; echoed
  bool write_marker = false;
  bool operator==(const TimeSyncRequest&) const = default;
};

struct TimeSyncResponse {
  static constexpr MessageType kType = MessageType::kTimeSyncResponse;
  static constexpr std::size_t kMaxPayloadSize = 25;
  std::int64_t host_time_ns = 0;   // echo of the request
  std::uint64_t module_rx_us = 0;  // module clock when the request was decoded
  std::uint64_t module_tx_us = 0;  // module clock when the response was encoded
  bool marker_written = false;
  bool operator==(const TimeSyncResponse&) const = default;
};

struct StartRecordingRequest {
  static constexpr MessageType kType = MessageType::kStartRecordingRequest;
  static constexpr std::size_t kMaxPayloadSize = 1 + kMaxNameLength + 4;
  RecordingName name;
  std::uint32_t duration_ms = 0;  // 0: until stopped
  bool operator==(const StartRecordingRequest&) const = default;
};

struct StartRecordingResponse {
  static constexpr MessageType kType = MessageType::kStartRecordingResponse;
  static constexpr std::size_t kMaxPayloadSize = 1 + kMaxNameLength + 4 + 8 + 4;
  RecordingName name;
  std::uint32_t recording_id = 0;   // as in the file header and every block
  std::uint64_t start_time_us = 0;  // module clock of the header's start
  std::uint32_t duration_ms = 0;
  bool operator==(const StartRecordingResponse&) const = default;
};

struct StopRecordingRequest {
  static constexpr MessageType kType = MessageType::kStopRecordingRequest;
  static constexpr std::size_t kMaxPayloadSize = 0;
  bool operator==(const StopRecordingRequest&) const = default;
};

/// was_recording = false: nothing was running (a retried stop); `recording` is then empty.
struct StopRecordingResponse {
  static constexpr MessageType kType = MessageType::kStopRecordingResponse;
  static constexpr std::size_t kMaxPayloadSize = 1 + 1 + kMaxNameLength + 17;
  bool was_recording = false;
  RecordingInfo recording;
  bool operator==(const StopRecordingResponse&) const = default;
};

struct StatusRequest {
  static constexpr MessageType kType = MessageType::kStatusRequest;
  static constexpr std::size_t kMaxPayloadSize = 0;
  bool operator==(const StatusRequest&) const = default;
};

/// StatusResponse::flags
inline constexpr std::uint8_t kStatusStreaming = 0x01;
inline constexpr std::uint8_t kStatusSensorOk = 0x02;   // chip answered and is configured
inline constexpr std::uint8_t kStatusStorageOk = 0x04;  // card mounted and writable

/// Counters of the current recording (or of the last one when idle); error counters since boot.
struct StatusResponse {
  static constexpr MessageType kType = MessageType::kStatusResponse;
  static constexpr std::size_t kMaxPayloadSize = 1 + 1 + 1 + kMaxNameLength + 8 + 4 * 8;
  ModuleState state = ModuleState::kIdle;
  std::uint8_t flags = 0;
  RecordingName recording;  // current or last recording; empty if none since boot
  std::uint64_t module_time_us = 0;
  std::uint32_t elapsed_ms = 0;       // since the recording started
  std::uint32_t imu_samples = 0;      // written
  std::uint32_t mag_samples = 0;      // written (changed samples only)
  std::uint32_t bytes_written = 0;    // file size so far
  std::uint32_t dropped_samples = 0;  // taken but not recorded: every block buffer waited for
                                      // the card (IMU + magnetometer)
  std::uint32_t missed_samples = 0;   // IMU grid slots never sampled: the sampler came a whole
                                      // period or more late
  std::uint32_t sensor_errors = 0;    // failed or implausible I2C reads since boot
  std::uint32_t storage_errors = 0;   // failed SD writes/syncs since boot
  bool operator==(const StatusResponse&) const = default;
};

struct ListRecordingsRequest {
  static constexpr MessageType kType = MessageType::kListRecordingsRequest;
  static constexpr std::size_t kMaxPayloadSize = 2;
  std::uint16_t first_index = 0;  // page start
  bool operator==(const ListRecordingsRequest&) const = default;
};

inline constexpr std::size_t kMaxListEntries = 8;

/// A page of the listing: entries[first_index … first_index + count). `generation` changes
/// whenever a recording is created or deleted: a client that sees it change between pages
/// restarts the listing.
struct ListRecordingsResponse {
  static constexpr MessageType kType = MessageType::kListRecordingsResponse;
  static constexpr std::size_t kMaxPayloadSize =
      4 + 2 + 2 + 1 + kMaxListEntries * (1 + kMaxNameLength + 17);
  std::uint32_t generation = 0;
  std::uint16_t total = 0;
  std::uint16_t first_index = 0;
  std::uint8_t count = 0;  // ≤ kMaxListEntries
  std::array<RecordingInfo, kMaxListEntries> entries{};
  std::span<const RecordingInfo> page() const { return std::span(entries).first(count); }
  bool operator==(const ListRecordingsResponse& o) const;
};

/// Reads [offset, offset + length) of a finished recording as blocks of block_size bytes
/// (PROTOCOL.md §5). Refused with kRecordingInProgress for the file being written.
struct ReadBlockRequest {
  static constexpr MessageType kType = MessageType::kReadBlockRequest;
  static constexpr std::size_t kMaxPayloadSize = 1 + kMaxNameLength + 4 + 4 + 2;
  RecordingName name;
  std::uint32_t offset = 0;
  std::uint32_t length = 0;      // bytes wanted (≥ 1); the module stops at the end of the file
  std::uint16_t block_size = 0;  // 1 … IdentifyResponse::max_block_size
  bool operator==(const ReadBlockRequest&) const = default;
};

inline constexpr std::size_t kBlockResponseHeaderSize = 8;

/// One block: data = file bytes [offset, offset + data.size()). A block shorter than the
/// request's block_size is the last of its request (end of range or of file).
struct ReadBlockResponse {
  static constexpr MessageType kType = MessageType::kReadBlockResponse;
  static constexpr std::size_t kMaxPayloadSize = kBlockResponseHeaderSize + kMaxBlockDataSize;
  std::uint32_t offset = 0;
  std::uint32_t file_size = 0;
  std::span<const std::uint8_t> data;  // view into the frame (or the sender's buffer)
  bool operator==(const ReadBlockResponse& o) const;
};

struct DeleteRecordingRequest {
  static constexpr MessageType kType = MessageType::kDeleteRecordingRequest;
  static constexpr std::size_t kMaxPayloadSize = 1 + kMaxNameLength;
  RecordingName name;
  bool operator==(const DeleteRecordingRequest&) const = default;
};

struct DeleteRecordingResponse {
  static constexpr MessageType kType = MessageType::kDeleteRecordingResponse;
  static constexpr std::size_t kMaxPayloadSize = 1 + kMaxNameLength;
  RecordingName name;
  bool operator==(const DeleteRecordingResponse&) const = default;
};

/// Live samples for an "is the sensor alive" check: every decimation-th IMU sample, every changed
/// mag sample and every temperature reading, as recording records (recording_format.hpp) in
/// StreamSamples frames. Stops after duration_ms (0: on StreamStop only).
struct StreamStartRequest {
  static constexpr MessageType kType = MessageType::kStreamStartRequest;
  static constexpr std::size_t kMaxPayloadSize = 6;
  std::uint16_t decimation = 1;  // ≥ 1
  std::uint32_t duration_ms = 0;
  bool operator==(const StreamStartRequest&) const = default;
};

struct StreamStartResponse {
  static constexpr MessageType kType = MessageType::kStreamStartResponse;
  static constexpr std::size_t kMaxPayloadSize = 6;
  std::uint16_t decimation = 1;
  std::uint32_t duration_ms = 0;
  bool operator==(const StreamStartResponse&) const = default;
};

struct StreamStopRequest {
  static constexpr MessageType kType = MessageType::kStreamStopRequest;
  static constexpr std::size_t kMaxPayloadSize = 0;
  bool operator==(const StreamStopRequest&) const = default;
};

struct StreamStopResponse {
  static constexpr MessageType kType = MessageType::kStreamStopResponse;
  static constexpr std::size_t kMaxPayloadSize = 4;
  std::uint32_t frames_sent = 0;
  bool operator==(const StreamStopResponse&) const = default;
};

/// Records payload: at most kMaxStreamRecordBytes of concatenated recording records.
inline constexpr std::size_t kMaxStreamRecordBytes = 496;

/// Sent with the request id of the StreamStart that began the stream; sequence counts from 0 and
/// reveals lost frames.
struct StreamSamples {
  static constexpr MessageType kType = MessageType::kStreamSamples;
  static constexpr std::size_t kMaxPayloadSize = 4 + kMaxStreamRecordBytes;
  std::uint32_t sequence = 0;
  std::span<const std::uint8_t> records;  // view: iterate with rec::RecordCursor
  bool operator==(const StreamSamples& o) const;
};

/// The error answer to any request (layout frozen across protocol versions, PROTOCOL.md §3.14).
struct ErrorResponse {
  static constexpr MessageType kType = MessageType::kErrorResponse;
  static constexpr std::size_t kMaxPayloadSize = 7;
  ErrorCode code = ErrorCode::kInternal;
  std::uint8_t request_type = 0;  // type byte of the failed request (may be unknown)
  std::uint8_t supported_version = kProtocolVersion;
  std::uint32_t detail = 0;  // code-specific: ConfigField, offending value …; informational
  bool operator==(const ErrorResponse&) const = default;
};

}  // namespace imurig::fw
