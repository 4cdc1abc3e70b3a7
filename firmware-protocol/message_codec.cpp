// One field list per message, shared by the encoder and the decoder (fields(io, m)), so the two
// directions cannot disagree about order or size. The layouts are tabulated in PROTOCOL.md §3.
#include "firmware-protocol/message_codec.hpp"

#include "firmware-protocol/byte_io.hpp"

namespace imurig::fw {
namespace {

/// Writes fields; any value the decoder would reject makes the whole encode fail.
class Encoder {
 public:
  explicit Encoder(std::span<std::uint8_t> out) : w_(out) {}

  void u8(std::uint8_t v) { w_.u8(v); }
  void u16(std::uint16_t v) { w_.u16(v); }
  void u32(std::uint32_t v) { w_.u32(v); }
  void u64(std::uint64_t v) { w_.u64(v); }
  void i64(std::int64_t v) { w_.i64(v); }
  void flag(bool v) { w_.u8(v ? 1 : 0); }
  void flags(std::uint8_t v, std::uint8_t known) {
    require((v & ~known) == 0);
    w_.u8(v);
  }
  template <class E>
  void enum8(E v, std::uint8_t max) {
    require(static_cast<std::uint8_t>(v) <= max);
    w_.u8(static_cast<std::uint8_t>(v));
  }
  template <class E>
  void any_enum8(E v) {
    w_.u8(static_cast<std::uint8_t>(v));
  }
  void name(const RecordingName& n, bool may_be_empty) {
    require(n.empty() ? may_be_empty : is_valid_recording_name(n.view()));
    w_.u8(static_cast<std::uint8_t>(n.size()));
    for (char c : n.view()) w_.u8(static_cast<std::uint8_t>(c));
  }
  void config(const SensorConfig& c) {
    require(validate(c) == ConfigField::kNone);
    write_sensor_config(w_, c);
  }
  void id16(const ModuleId& id) { w_.bytes(id); }
  void count(std::uint8_t n, std::size_t max) {
    require(n <= max);
    w_.u8(n);
  }
  /// The rest of the payload: a view of at most max bytes.
  void tail(std::span<const std::uint8_t> data, std::size_t max) {
    require(data.size() <= max);
    w_.bytes(data);
  }
  void require(bool condition) { valid_ = valid_ && condition; }

  std::optional<std::size_t> result() const {
    if (!valid_ || !w_.ok()) return std::nullopt;
    return w_.size();
  }

 private:
  ByteWriter w_;
  bool valid_ = true;
};

/// Reads fields; values out of range mark the payload invalid.
class Decoder {
 public:
  explicit Decoder(std::span<const std::uint8_t> in) : r_(in) {}

  void u8(std::uint8_t& v) { v = r_.u8(); }
  void u16(std::uint16_t& v) { v = r_.u16(); }
  void u32(std::uint32_t& v) { v = r_.u32(); }
  void u64(std::uint64_t& v) { v = r_.u64(); }
  void i64(std::int64_t& v) { v = r_.i64(); }
  void flag(bool& v) {
    const std::uint8_t b = r_.u8();
    require(b <= 1);
    v = b == 1;
  }
  void flags(std::uint8_t& v, std::uint8_t known) {
    v = r_.u8();
    require((v & ~known) == 0);
  }
  template <class E>
  void enum8(E& v, std::uint8_t max) {
    const std::uint8_t b = r_.u8();
    require(b <= max);
    v = static_cast<E>(b);
  }
  template <class E>
  void any_enum8(E& v) {
    v = static_cast<E>(r_.u8());
  }
  void name(RecordingName& n, bool may_be_empty) {
    const std::uint8_t size = r_.u8();
    if (size > kMaxNameLength) {
      require(false);
      r_.bytes(size);
      return;
    }
    const std::span<const std::uint8_t> bytes = r_.bytes(size);
    std::array<char, kMaxNameLength> chars{};
    for (std::size_t i = 0; i < bytes.size(); ++i) chars[i] = static_cast<char>(bytes[i]);
    const std::string_view text(chars.data(), bytes.size());
    n.assign(text);
    require(text.empty() ? may_be_empty : is_valid_recording_name(text));
  }
  void config(SensorConfig& c) {
    c = read_sensor_config(r_);
    require(validate(c) == ConfigField::kNone);
  }
  void id16(ModuleId& id) {
    const std::span<const std::uint8_t> b = r_.bytes(id.size());
    for (std::size_t i = 0; i < b.size(); ++i) id[i] = b[i];
  }
  void count(std::uint8_t& n, std::size_t max) {
    n = r_.u8();
    if (n > max) {
      require(false);
      n = 0;  // never loop past the fixed array
    }
  }
  void tail(std::span<const std::uint8_t>& data, std::size_t max) {
    data = r_.bytes(r_.remaining());
    require(data.size() <= max);
  }
  void require(bool condition) { valid_ = valid_ && condition; }

  DecodeStatus result() const {
    // A short payload explains any odd value read past its end; an invalid value explains
    // bytes left over (e.g. an entry count over the limit).
    if (!r_.ok()) return DecodeStatus::kTruncated;
    if (!valid_) return DecodeStatus::kInvalidValue;
    return r_.remaining() != 0 ? DecodeStatus::kTrailingBytes : DecodeStatus::kOk;
  }

 private:
  ByteReader r_;
  bool valid_ = true;
};

constexpr std::uint8_t kRecordingFlagsKnown = kRecordingActive | kRecordingInterrupted;
constexpr std::uint8_t kStatusFlagsKnown = kStatusStreaming | kStatusSensorOk | kStatusStorageOk;

template <class Io>
void fields(Io& io, RecordingInfo& m) {
  io.name(m.name, false);
  io.u32(m.size_bytes);
  io.u32(m.imu_samples);
  io.u32(m.mag_samples);
  io.u32(m.crc32c);
  io.flags(m.flags, kRecordingFlagsKnown);
}

template <class Io>
void fields(Io& io, IdentifyRequest& m) {
  io.u32(m.session);
}
template <class Io>
void fields(Io&, ReadConfigRequest&) {}
template <class Io>
void fields(Io&, StopRecordingRequest&) {}
template <class Io>
void fields(Io&, StatusRequest&) {}
template <class Io>
void fields(Io&, StreamStopRequest&) {}

template <class Io>
void fields(Io& io, IdentifyResponse& m) {
  io.u8(m.protocol_version);
  io.u8(m.firmware.major);
  io.u8(m.firmware.minor);
  io.u8(m.firmware.patch);
  io.id16(m.module_id);
  io.u8(m.sensor.chip_id);
  io.u8(m.sensor.acc_id);
  io.u8(m.sensor.mag_id);
  io.u8(m.sensor.gyr_id);
  io.u16(m.sensor.sw_revision);
  io.u8(m.sensor.bootloader_version);
  io.u64(m.storage_capacity_bytes);
  io.u64(m.storage_free_bytes);
  io.u32(m.tick_hz);
  io.u16(m.max_block_size);
  io.u32(m.session);
  io.require(m.storage_free_bytes <= m.storage_capacity_bytes);
  io.require(m.max_block_size >= 1 && m.max_block_size <= kMaxBlockDataSize);
  io.require(m.tick_hz != 0);
}

template <class Io>
void fields(Io& io, ConfigureRequest& m) {
  io.config(m.config);
}
template <class Io>
void fields(Io& io, ConfigureResponse& m) {
  io.config(m.config);
}
template <class Io>
void fields(Io& io, ReadConfigResponse& m) {
  io.config(m.config);
}

template <class Io>
void fields(Io& io, TimeSyncRequest& m) {
  io.i64(m.host_time_ns);
  io.flag(m.write_marker);
}

template <class Io>
void fields(Io& io, TimeSyncResponse& m) {
  io.i64(m.host_time_ns);
  io.u64(m.module_rx_us);
  io.u64(m.module_tx_us);
  io.flag(m.marker_written);
  io.require(m.module_tx_us >= m.module_rx_us);
}

template <class Io>
void fields(Io& io, StartRecordingRequest& m) {
  io.name(m.name, false);
  io.u32(m.duration_ms);
}

template <class Io>
void fields(Io& io, StartRecordingResponse& m) {
  io.name(m.name, false);
  io.u32(m.recording_id);
  io.u64(m.start_time_us);
  io.u32(m.duration_ms);
}

template <class Io>
void fields(Io& io, StopRecordingResponse& m) {
  io.flag(m.was_recording);
  if (m.was_recording) {
    fields(io, m.recording);
  } else {
    io.require(m.recording == RecordingInfo{});
  }
}

template <class Io>
void fields(Io& io, StatusResponse& m) {
  io.enum8(m.state, 1);
  io.flags(m.flags, kStatusFlagsKnown);
  io.name(m.recording, true);
  io.u64(m.module_time_us);
  io.u32(m.elapsed_ms);
  io.u32(m.imu_samples);
  io.u32(m.mag_samples);
  io.u32(m.bytes_written);
  io.u32(m.dropped_samples);
  io.u32(m.missed_samples);
  io.u32(m.sensor_errors);
  io.u32(m.storage_errors);
  io.require(m.state == ModuleState::kIdle || !m.recording.empty());
}

template <class Io>
void fields(Io& io, ListRecordingsRequest& m) {
  io.u16(m.first_index);
}

template <class Io>
void fields(Io& io, ListRecordingsResponse& m) {
  io.u32(m.generation);
  io.u16(m.total);
  io.u16(m.first_index);
  io.count(m.count, kMaxListEntries);
  for (std::size_t i = 0; i < m.count; ++i) fields(io, m.entries[i]);
  io.require(static_cast<std::uint32_t>(m.first_index) + m.count <= m.total ||
             (m.count == 0 && m.first_index >= m.total));
}

template <class Io>
void fields(Io& io, ReadBlockRequest& m) {
  io.name(m.name, false);
  io.u32(m.offset);
  io.u32(m.length);
  io.u16(m.block_size);
  io.require(m.length >= 1);
  io.require(m.block_size >= 1 && m.block_size <= kMaxBlockDataSize);
}

template <class Io>
void fields(Io& io, ReadBlockResponse& m) {
  io.u32(m.offset);
  io.u32(m.file_size);
  io.tail(m.data, kMaxBlockDataSize);
  io.require(static_cast<std::uint64_t>(m.offset) + m.data.size() <= m.file_size);
}

template <class Io>
void fields(Io& io, DeleteRecordingRequest& m) {
  io.name(m.name, false);
}
template <class Io>
void fields(Io& io, DeleteRecordingResponse& m) {
  io.name(m.name, false);
}

template <class Io>
void fields(Io& io, StreamStartRequest& m) {
  io.u16(m.decimation);
  io.u32(m.duration_ms);
  io.require(m.decimation >= 1);
}
template <class Io>
void fields(Io& io, StreamStartResponse& m) {
  io.u16(m.decimation);
  io.u32(m.duration_ms);
  io.require(m.decimation >= 1);
}
template <class Io>
void fields(Io& io, StreamStopResponse& m) {
  io.u32(m.frames_sent);
}

template <class Io>
void fields(Io& io, StreamSamples& m) {
  io.u32(m.sequence);
  io.tail(m.records, kMaxStreamRecordBytes);
}

template <class Io>
void fields(Io& io, ErrorResponse& m) {
  // Codes beyond kInternal decode (a newer module may send them); kNone never travels.
  io.any_enum8(m.code);
  io.require(m.code != ErrorCode::kNone);
  io.u8(m.request_type);
  io.u8(m.supported_version);
  io.u32(m.detail);
}

template <class M>
std::optional<std::size_t> encode_with_fields(const M& msg, std::span<std::uint8_t> out) {
  Encoder enc(out);
  M copy = msg;  // fields() takes a mutable reference for both directions
  fields(enc, copy);
  return enc.result();
}

template <class M>
DecodeStatus decode_with_fields(std::span<const std::uint8_t> in, M& out) {
  Decoder dec(in);
  out = M{};
  fields(dec, out);
  return dec.result();
}

}  // namespace

bool ListRecordingsResponse::operator==(const ListRecordingsResponse& o) const {
  if (generation != o.generation || total != o.total || first_index != o.first_index ||
      count != o.count) {
    return false;
  }
  for (std::size_t i = 0; i < count && i < kMaxListEntries; ++i) {
    if (!(entries[i] == o.entries[i])) return false;
  }
  return true;
}

namespace {
bool same_bytes(std::span<const std::uint8_t> a, std::span<const std::uint8_t> b) {
  if (a.size() != b.size()) return false;
  for (std::size_t i = 0; i < a.size(); ++i) {
    if (a[i] != b[i]) return false;
  }
  return true;
}
}  // namespace

bool ReadBlockResponse::operator==(const ReadBlockResponse& o) const {
  return offset == o.offset && file_size == o.file_size && same_bytes(data, o.data);
}

bool StreamSamples::operator==(const StreamSamples& o) const {
  return sequence == o.sequence && same_bytes(records, o.records);
}

#define IMURIG_FW_DEFINE_CODEC(M)                                                        \
  std::optional<std::size_t> encode_payload(const M& msg, std::span<std::uint8_t> out) { \
    return encode_with_fields(msg, out);                                                 \
  }                                                                                      \
  DecodeStatus decode_payload(std::span<const std::uint8_t> in, M& out) {                \
    return decode_with_fields(in, out);                                                  \
  }
IMURIG_FW_DEFINE_CODEC(IdentifyRequest)
IMURIG_FW_DEFINE_CODEC(IdentifyResponse)
IMURIG_FW_DEFINE_CODEC(ConfigureRequest)
IMURIG_FW_DEFINE_CODEC(ConfigureResponse)
IMURIG_FW_DEFINE_CODEC(ReadConfigRequest)
IMURIG_FW_DEFINE_CODEC(ReadConfigResponse)
IMURIG_FW_DEFINE_CODEC(TimeSyncRequest)
IMURIG_FW_DEFINE_CODEC(TimeSyncResponse)
IMURIG_FW_DEFINE_CODEC(StartRecordingRequest)
IMURIG_FW_DEFINE_CODEC(StartRecordingResponse)
IMURIG_FW_DEFINE_CODEC(StopRecordingRequest)
IMURIG_FW_DEFINE_CODEC(StopRecordingResponse)
IMURIG_FW_DEFINE_CODEC(StatusRequest)
IMURIG_FW_DEFINE_CODEC(StatusResponse)
IMURIG_FW_DEFINE_CODEC(ListRecordingsRequest)
IMURIG_FW_DEFINE_CODEC(ListRecordingsResponse)
IMURIG_FW_DEFINE_CODEC(ReadBlockRequest)
IMURIG_FW_DEFINE_CODEC(ReadBlockResponse)
IMURIG_FW_DEFINE_CODEC(DeleteRecordingRequest)
IMURIG_FW_DEFINE_CODEC(DeleteRecordingResponse)
IMURIG_FW_DEFINE_CODEC(StreamStartRequest)
IMURIG_FW_DEFINE_CODEC(StreamStartResponse)
IMURIG_FW_DEFINE_CODEC(StreamStopRequest)
IMURIG_FW_DEFINE_CODEC(StreamStopResponse)
IMURIG_FW_DEFINE_CODEC(StreamSamples)
IMURIG_FW_DEFINE_CODEC(ErrorResponse)
#undef IMURIG_FW_DEFINE_CODEC

std::size_t encode_read_block_frame(std::uint16_t request_id, std::uint32_t offset,
                                    std::uint32_t file_size, std::span<const std::uint8_t> data,
                                    std::span<std::uint8_t> out) {
  if (data.size() > kMaxBlockDataSize) return 0;
  if (static_cast<std::uint64_t>(offset) + data.size() > file_size) return 0;
  std::array<std::uint8_t, kBlockResponseHeaderSize> head{};
  store_u32(&head[0], offset);
  store_u32(&head[4], file_size);
  FrameHeader header;
  header.type = MessageType::kReadBlockResponse;
  header.request_id = request_id;
  return encode_frame(header, head, data, out);
}

std::optional<ErrorResponse> check_request_header(const FrameHeader& header) {
  ErrorResponse e;
  e.request_type = to_byte(header.type);
  e.supported_version = kProtocolVersion;
  if (header.version != kProtocolVersion) {
    e.code = ErrorCode::kUnsupportedVersion;
    e.detail = header.version;
    return e;
  }
  if (!is_request(header.type)) {
    e.code = ErrorCode::kUnknownType;
    return e;
  }
  return std::nullopt;
}

}  // namespace imurig::fw
