// Recording file format version 1 (PROTOCOL.md §7): what the module writes to SD and what a
// download delivers byte for byte.
//
// A file is a sequence of 512-byte storage blocks (one SD sector each), written in order:
//   block  0     the file header (flag kBlockFlagHeader)
//   blocks 1…n   tagged records; the last block of a closed recording has kBlockFlagFinal
// Each block: magic "IMRB", sequence u32 (= block index), recording id u32, data length u16,
// flags u16, 492 data bytes (unused tail zero), CRC-32 of bytes 0…507. Records never span
// blocks, so every block that passes its checks decodes on its own: after a power loss the file
// decodes up to the last complete block, and stale sectors (other recording id, wrong sequence,
// bad CRC) are recognised instead of decoded as garbage.
// A record: tag u8, payload length u8, payload. Readers skip tags they do not know and ignore
// payload bytes beyond the fields they know, so new record types (a pressure sensor) and
// appended fields do not break old readers. Ticks are the module's 32-bit µs clock; readers
// extend them to 64 bit (tick_extender.hpp). Freestanding.
#pragma once

#include <array>
#include <cstddef>
#include <cstdint>
#include <span>

#include "firmware-protocol/messages.hpp"
#include "firmware-protocol/sensor_config.hpp"

namespace imurig::fw::rec {

inline constexpr std::uint16_t kFormatVersion = 1;

inline constexpr std::size_t kBlockSize = 512;
inline constexpr std::size_t kBlockHeaderSize = 16;
inline constexpr std::size_t kBlockCrcSize = 4;
inline constexpr std::size_t kBlockDataSize = kBlockSize - kBlockHeaderSize - kBlockCrcSize;
inline constexpr std::array<std::uint8_t, 4> kBlockMagic = {'I', 'M', 'R', 'B'};

inline constexpr std::uint16_t kBlockFlagHeader = 0x0001;  // block 0: the file header
inline constexpr std::uint16_t kBlockFlagFinal = 0x0002;   // last block of a closed recording

using BlockSpan = std::span<std::uint8_t, kBlockSize>;
using ConstBlockSpan = std::span<const std::uint8_t, kBlockSize>;

// ---- blocks -------------------------------------------------------------------------------------

struct BlockInfo {
  std::uint32_t sequence = 0;
  std::uint32_t recording_id = 0;
  std::uint16_t data_length = 0;
  std::uint16_t flags = 0;  // unknown bits are ignored by readers
  bool operator==(const BlockInfo&) const = default;
};

enum class BlockStatus : std::uint8_t {
  kOk = 0,
  kBadMagic,
  kBadCrc,
  kBadLength,  // data length > kBlockDataSize
};

/// Writes the block header and CRC around the data already in block[16 … 16 + data_length),
/// zeroing the unused tail. data_length must be ≤ kBlockDataSize.
void seal_block(BlockSpan block, const BlockInfo& info);

/// Checks magic, length and CRC; on kOk fills `info` (sequence and id are the caller's to check).
BlockStatus parse_block(ConstBlockSpan block, BlockInfo& info);

/// The data area of a block whose `info` parsed.
inline std::span<const std::uint8_t> block_data(ConstBlockSpan block, const BlockInfo& info) {
  return std::span<const std::uint8_t>(block).subspan(kBlockHeaderSize, info.data_length);
}

// ---- file header --------------------------------------------------------------------------------

struct RecordingHeader {
  std::uint16_t format_version = kFormatVersion;
  std::uint32_t recording_id = 0;  // also in every block; differs between recordings
  ModuleId module_id{};
  FirmwareVersion firmware;
  SensorIds sensor;
  SensorConfig config;              // every range, bandwidth, output and read rate
  std::uint64_t start_time_us = 0;  // 64-bit module clock at start; low 32 bits = first tick base
  std::uint32_t tick_hz = 1'000'000;
  std::uint32_t duration_ms = 0;  // requested; 0: until stopped
  RecordingName name;
  bool operator==(const RecordingHeader&) const = default;
};

inline constexpr std::size_t kHeaderFixedSize = 68;  // fields before the name
inline constexpr std::size_t kMaxHeaderSize = kHeaderFixedSize + 1 + kMaxNameLength;

enum class HeaderStatus : std::uint8_t {
  kOk = 0,
  kTruncated,           // shorter than the version-1 fields
  kUnsupportedVersion,  // format_version ≠ kFormatVersion (incompatible by definition)
  kInvalidValue,        // config, name or tick rate invalid
};

/// Header bytes for block 0's data area: the size, or 0 if the header is invalid.
std::size_t encode_header(const RecordingHeader& header, std::span<std::uint8_t> out);
/// Decodes block 0's data area; bytes after the known fields are ignored (later extensions).
HeaderStatus decode_header(std::span<const std::uint8_t> data, RecordingHeader& out);

// ---- records ------------------------------------------------------------------------------------

enum class RecordTag : std::uint8_t {
  kImu = 0x01,          // gyro + accelerometer sample
  kMag = 0x02,          // magnetometer sample (only changed ones, stamped at the read tick)
  kTemperature = 0x03,  // chip temperature
  kMarker = 0x04,       // e.g. host sync point
  kEvent = 0x05,        // dropped samples, sensor read errors
  // 0x06 … 0xFF unassigned; 0x06 is planned for a pressure sensor. Readers skip unknown tags.
};

inline constexpr std::size_t kRecordHeaderSize = 2;  // tag, payload length
inline constexpr std::size_t kImuPayloadSize = 16;
inline constexpr std::size_t kMagPayloadSize = 10;
inline constexpr std::size_t kTemperaturePayloadSize = 5;
inline constexpr std::size_t kMarkerPayloadSize = 17;
inline constexpr std::size_t kEventPayloadSize = 9;
inline constexpr std::size_t kMaxRecordSize = kRecordHeaderSize + 255;

using Triad = std::array<std::int16_t, 3>;  // x, y, z register counts

struct ImuRecord {
  std::uint32_t tick = 0;  // µs, read of the data registers
  Triad gyr{};
  Triad acc{};
  bool operator==(const ImuRecord&) const = default;
};

struct MagRecord {
  std::uint32_t tick = 0;
  Triad mag{};
  bool operator==(const MagRecord&) const = default;
};

struct TemperatureRecord {
  std::uint32_t tick = 0;
  std::int8_t counts = 0;  // TEMP register; °C per SensorConfig::unit_sel
  bool operator==(const TemperatureRecord&) const = default;
};

enum class MarkerKind : std::uint8_t {
  kHostSync = 1,  // a TimeSync request with write_marker: value = its request id
};

struct MarkerRecord {
  std::uint32_t tick = 0;
  MarkerKind kind = MarkerKind::kHostSync;  // other values pass through unchanged
  std::uint32_t value = 0;
  std::int64_t host_time_ns = 0;
  bool operator==(const MarkerRecord&) const = default;
};

enum class EventKind : std::uint8_t {
  kImuSamplesDropped = 1,  // count IMU samples were not recorded (buffer full) before `tick`
  kMagSamplesDropped = 2,
  kSensorReadError = 3,  // count failed register reads since the last such event
};

struct EventRecord {
  std::uint32_t tick = 0;
  EventKind kind = EventKind::kImuSamplesDropped;  // other values pass through unchanged
  std::uint32_t count = 0;
  bool operator==(const EventRecord&) const = default;
};

/// Record bytes (tag, length, payload) into `out`: the size, or 0 if `out` is too small.
std::size_t encode_record(const ImuRecord& r, std::span<std::uint8_t> out);
std::size_t encode_record(const MagRecord& r, std::span<std::uint8_t> out);
std::size_t encode_record(const TemperatureRecord& r, std::span<std::uint8_t> out);
std::size_t encode_record(const MarkerRecord& r, std::span<std::uint8_t> out);
std::size_t encode_record(const EventRecord& r, std::span<std::uint8_t> out);

/// A record as found in a block: its tag and a view of its payload.
struct RawRecord {
  std::uint8_t tag = 0;
  std::span<const std::uint8_t> payload;
};

/// Walks the records of one block's data (or of a StreamSamples payload).
class RecordCursor {
 public:
  enum class Status : std::uint8_t { kRecord, kEnd, kMalformed };

  explicit RecordCursor(std::span<const std::uint8_t> data) : data_(data) {}

  /// kRecord and `out` filled; kEnd after the last record; kMalformed if a record runs past the
  /// end (the rest of the data is then unusable; further calls return kMalformed).
  Status next(RawRecord& out);

 private:
  std::span<const std::uint8_t> data_;
  std::size_t pos_ = 0;
  bool malformed_ = false;
};

/// Typed views of a RawRecord of the matching tag: false if the payload is shorter than the
/// version-1 fields (longer payloads carry appended fields, which are ignored).
bool decode_record(const RawRecord& raw, ImuRecord& out);
bool decode_record(const RawRecord& raw, MagRecord& out);
bool decode_record(const RawRecord& raw, TemperatureRecord& out);
bool decode_record(const RawRecord& raw, MarkerRecord& out);
bool decode_record(const RawRecord& raw, EventRecord& out);

}  // namespace imurig::fw::rec
