#include "firmware-protocol/recording_format.hpp"

#include "firmware-protocol/byte_io.hpp"
#include "firmware-protocol/crc32.hpp"

namespace imurig::fw::rec {
namespace {

constexpr std::size_t kCrcOffset = kBlockSize - kBlockCrcSize;

/// Starts a record: tag and length, leaving the writer at the payload.
void record_head(ByteWriter& w, RecordTag tag, std::size_t payload_size) {
  w.u8(static_cast<std::uint8_t>(tag));
  w.u8(static_cast<std::uint8_t>(payload_size));
}

void write_triad(ByteWriter& w, const Triad& t) {
  w.i16(t[0]);
  w.i16(t[1]);
  w.i16(t[2]);
}

Triad read_triad(ByteReader& r) {
  Triad t{};
  t[0] = r.i16();
  t[1] = r.i16();
  t[2] = r.i16();
  return t;
}

std::size_t finish(const ByteWriter& w) {
  return w.ok() ? w.size() : 0;
}

}  // namespace

void seal_block(BlockSpan block, const BlockInfo& info) {
  const std::size_t used = info.data_length <= kBlockDataSize ? info.data_length : kBlockDataSize;
  for (std::size_t i = 0; i < kBlockMagic.size(); ++i) block[i] = kBlockMagic[i];
  store_u32(&block[4], info.sequence);
  store_u32(&block[8], info.recording_id);
  store_u16(&block[12], static_cast<std::uint16_t>(used));
  store_u16(&block[14], info.flags);
  for (std::size_t i = kBlockHeaderSize + used; i < kCrcOffset; ++i) block[i] = 0;
  store_u32(&block[kCrcOffset], crc32(std::span<const std::uint8_t>(block).first(kCrcOffset)));
}

BlockStatus parse_block(ConstBlockSpan block, BlockInfo& info) {
  for (std::size_t i = 0; i < kBlockMagic.size(); ++i) {
    if (block[i] != kBlockMagic[i]) return BlockStatus::kBadMagic;
  }
  if (crc32(block.first(kCrcOffset)) != load_u32(&block[kCrcOffset])) return BlockStatus::kBadCrc;
  info.sequence = load_u32(&block[4]);
  info.recording_id = load_u32(&block[8]);
  info.data_length = load_u16(&block[12]);
  info.flags = load_u16(&block[14]);
  if (info.data_length > kBlockDataSize) return BlockStatus::kBadLength;
  return BlockStatus::kOk;
}

std::size_t encode_header(const RecordingHeader& h, std::span<std::uint8_t> out) {
  if (h.format_version != kFormatVersion || h.tick_hz == 0) return 0;
  if (validate(h.config) != ConfigField::kNone) return 0;
  if (!is_valid_recording_name(h.name.view())) return 0;
  ByteWriter w(out);
  w.u16(h.format_version);
  w.u32(h.recording_id);
  w.bytes(h.module_id);
  w.u8(h.firmware.major);
  w.u8(h.firmware.minor);
  w.u8(h.firmware.patch);
  w.u8(h.sensor.chip_id);
  w.u8(h.sensor.acc_id);
  w.u8(h.sensor.mag_id);
  w.u8(h.sensor.gyr_id);
  w.u16(h.sensor.sw_revision);
  w.u8(h.sensor.bootloader_version);
  write_sensor_config(w, h.config);
  w.u64(h.start_time_us);
  w.u32(h.tick_hz);
  w.u32(h.duration_ms);
  w.u8(static_cast<std::uint8_t>(h.name.size()));
  for (char c : h.name.view()) w.u8(static_cast<std::uint8_t>(c));
  return finish(w);
}

HeaderStatus decode_header(std::span<const std::uint8_t> data, RecordingHeader& h) {
  h = RecordingHeader{};
  ByteReader r(data);
  h.format_version = r.u16();
  if (!r.ok()) return HeaderStatus::kTruncated;
  if (h.format_version != kFormatVersion) return HeaderStatus::kUnsupportedVersion;
  h.recording_id = r.u32();
  const std::span<const std::uint8_t> id = r.bytes(h.module_id.size());
  for (std::size_t i = 0; i < id.size(); ++i) h.module_id[i] = id[i];
  h.firmware.major = r.u8();
  h.firmware.minor = r.u8();
  h.firmware.patch = r.u8();
  h.sensor.chip_id = r.u8();
  h.sensor.acc_id = r.u8();
  h.sensor.mag_id = r.u8();
  h.sensor.gyr_id = r.u8();
  h.sensor.sw_revision = r.u16();
  h.sensor.bootloader_version = r.u8();
  h.config = read_sensor_config(r);
  h.start_time_us = r.u64();
  h.tick_hz = r.u32();
  h.duration_ms = r.u32();
  const std::uint8_t name_size = r.u8();
  if (!r.ok()) return HeaderStatus::kTruncated;
  if (name_size > kMaxNameLength) return HeaderStatus::kInvalidValue;
  const std::span<const std::uint8_t> name = r.bytes(name_size);
  if (!r.ok()) return HeaderStatus::kTruncated;
  std::array<char, kMaxNameLength> chars{};
  for (std::size_t i = 0; i < name.size(); ++i) chars[i] = static_cast<char>(name[i]);
  const std::string_view text(chars.data(), name.size());
  if (!is_valid_recording_name(text)) return HeaderStatus::kInvalidValue;
  h.name.assign(text);
  if (validate(h.config) != ConfigField::kNone || h.tick_hz == 0) {
    return HeaderStatus::kInvalidValue;
  }
  return HeaderStatus::kOk;  // bytes after the name: later extensions, ignored
}

std::size_t encode_record(const ImuRecord& r, std::span<std::uint8_t> out) {
  ByteWriter w(out);
  record_head(w, RecordTag::kImu, kImuPayloadSize);
  w.u32(r.tick);
  write_triad(w, r.gyr);
  write_triad(w, r.acc);
  return finish(w);
}

std::size_t encode_record(const MagRecord& r, std::span<std::uint8_t> out) {
  ByteWriter w(out);
  record_head(w, RecordTag::kMag, kMagPayloadSize);
  w.u32(r.tick);
  write_triad(w, r.mag);
  return finish(w);
}

std::size_t encode_record(const TemperatureRecord& r, std::span<std::uint8_t> out) {
  ByteWriter w(out);
  record_head(w, RecordTag::kTemperature, kTemperaturePayloadSize);
  w.u32(r.tick);
  w.i8(r.counts);
  return finish(w);
}

std::size_t encode_record(const MarkerRecord& r, std::span<std::uint8_t> out) {
  ByteWriter w(out);
  record_head(w, RecordTag::kMarker, kMarkerPayloadSize);
  w.u32(r.tick);
  w.u8(static_cast<std::uint8_t>(r.kind));
  w.u32(r.value);
  w.i64(r.host_time_ns);
  return finish(w);
}

std::size_t encode_record(const EventRecord& r, std::span<std::uint8_t> out) {
  ByteWriter w(out);
  record_head(w, RecordTag::kEvent, kEventPayloadSize);
  w.u32(r.tick);
  w.u8(static_cast<std::uint8_t>(r.kind));
  w.u32(r.count);
  return finish(w);
}

RecordCursor::Status RecordCursor::next(RawRecord& out) {
  if (malformed_) return Status::kMalformed;
  if (pos_ >= data_.size()) return Status::kEnd;
  if (data_.size() - pos_ < kRecordHeaderSize) {
    malformed_ = true;
    return Status::kMalformed;
  }
  const std::uint8_t tag = data_[pos_];
  const std::size_t size = data_[pos_ + 1];
  if (size > data_.size() - pos_ - kRecordHeaderSize) {
    malformed_ = true;
    return Status::kMalformed;
  }
  out.tag = tag;
  out.payload = data_.subspan(pos_ + kRecordHeaderSize, size);
  pos_ += kRecordHeaderSize + size;
  return Status::kRecord;
}

bool decode_record(const RawRecord& raw, ImuRecord& out) {
  if (raw.tag != static_cast<std::uint8_t>(RecordTag::kImu) || raw.payload.size() < kImuPayloadSize)
    return false;
  ByteReader r(raw.payload);
  out.tick = r.u32();
  out.gyr = read_triad(r);
  out.acc = read_triad(r);
  return true;
}

bool decode_record(const RawRecord& raw, MagRecord& out) {
  if (raw.tag != static_cast<std::uint8_t>(RecordTag::kMag) || raw.payload.size() < kMagPayloadSize)
    return false;
  ByteReader r(raw.payload);
  out.tick = r.u32();
  out.mag = read_triad(r);
  return true;
}

bool decode_record(const RawRecord& raw, TemperatureRecord& out) {
  if (raw.tag != static_cast<std::uint8_t>(RecordTag::kTemperature) ||
      raw.payload.size() < kTemperaturePayloadSize)
    return false;
  ByteReader r(raw.payload);
  out.tick = r.u32();
  out.counts = r.i8();
  return true;
}

bool decode_record(const RawRecord& raw, MarkerRecord& out) {
  if (raw.tag != static_cast<std::uint8_t>(RecordTag::kMarker) ||
      raw.payload.size() < kMarkerPayloadSize)
    return false;
  ByteReader r(raw.payload);
  out.tick = r.u32();
  out.kind = static_cast<MarkerKind>(r.u8());
  out.value = r.u32();
  out.host_time_ns = r.i64();
  return true;
}

bool decode_record(const RawRecord& raw, EventRecord& out) {
  if (raw.tag != static_cast<std::uint8_t>(RecordTag::kEvent) ||
      raw.payload.size() < kEventPayloadSize)
    return false;
  ByteReader r(raw.payload);
  out.tick = r.u32();
  out.kind = static_cast<EventKind>(r.u8());
  out.count = r.u32();
  return true;
}

}  // namespace imurig::fw::rec
