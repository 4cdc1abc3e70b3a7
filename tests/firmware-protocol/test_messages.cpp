// Round trips of every message (payload and whole frame), exact payload sizes, refusal of invalid
// values on both sides, the frozen error layout, request checks and the response cache.
#include <gtest/gtest.h>

#include <array>
#include <string>
#include <vector>

#include "firmware-protocol/message_codec.hpp"
#include "firmware-protocol/recording_format.hpp"
#include "firmware-protocol/response_cache.hpp"
#include "tests/firmware-protocol/proto_test_util.hpp"

namespace imurig::fw {
namespace {

RecordingName name(std::string_view text) {
  return *RecordingName::make(text);
}

const std::string kLongName(kMaxNameLength, 'n');

template <class M>
constexpr bool kHasTail = std::is_same_v<M, ReadBlockResponse> || std::is_same_v<M, StreamSamples>;

template <class M>
void expect_round_trip(const M& m, bool expect_max_size = false) {
  SCOPED_TRACE(std::string(to_string(M::kType)));
  std::array<std::uint8_t, M::kMaxPayloadSize + 8> buf{};
  const auto n = encode_payload(m, buf);
  ASSERT_TRUE(n.has_value());
  ASSERT_LE(*n, M::kMaxPayloadSize);
  if (expect_max_size) {
    EXPECT_EQ(*n, M::kMaxPayloadSize);
  }
  const std::span<const std::uint8_t> payload(buf.data(), *n);

  M back;
  ASSERT_EQ(decode_payload(payload, back), DecodeStatus::kOk);
  EXPECT_TRUE(back == m);

  if constexpr (!kHasTail<M>) {
    for (std::size_t cut = 0; cut < *n; ++cut) {
      M part;
      EXPECT_NE(decode_payload(payload.first(cut), part), DecodeStatus::kOk) << cut;
    }
    M longer;
    EXPECT_EQ(decode_payload(std::span<const std::uint8_t>(buf.data(), *n + 1), longer),
              DecodeStatus::kTrailingBytes);
  }

  // The same through a whole frame and the streaming decoder.
  std::vector<std::uint8_t> wire(max_encoded_frame_size(M::kMaxPayloadSize));
  const std::size_t w = encode_message(m, 0x4321, wire);
  ASSERT_GT(w, 0u);
  test::FrameCollector got;
  got.feed(std::span(wire).first(w));
  ASSERT_EQ(got.frames.size(), 1u);
  EXPECT_EQ(got.frames[0].header.type, M::kType);
  EXPECT_EQ(got.frames[0].header.request_id, 0x4321);
  FrameView view{got.frames[0].header, got.frames[0].payload};
  M via_frame;
  ASSERT_EQ(decode_message(view, via_frame), DecodeStatus::kOk);
  EXPECT_TRUE(via_frame == m);
  ErrorResponse wrong;
  EXPECT_EQ(decode_message(view, wrong),
            M::kType == MessageType::kErrorResponse ? DecodeStatus::kOk : DecodeStatus::kWrongType);
}

SensorConfig unusual_config() {
  SensorConfig c;
  c.unit_sel = kUnitSelAccMg | kUnitSelTempF;
  c.acc_range = bno055::AccRange::k16g;
  c.acc_bandwidth = AccBandwidth::k1000Hz;
  c.gyr_range = bno055::GyrRange::k125;
  c.gyr_bandwidth = GyrBandwidth::k32Hz;
  c.mag_rate = MagOutputRate::k30Hz;
  c.mag_mode = MagOperationMode::kHighAccuracy;
  c.imu_period_us = 5'000;
  c.mag_period_us = 0;
  c.temp_period_us = 60'000'000;
  return c;
}

RecordingInfo info(std::string_view n, std::uint32_t k) {
  return {name(n), 512 * k, 100 * k, 40 * k, 0xC0FFEE00u + k, kRecordingInterrupted};
}

TEST(Messages, EveryRequestAndResponseRoundTrips) {
  expect_round_trip(IdentifyRequest{}, true);

  IdentifyResponse id;
  id.firmware = {2, 7, 13};
  for (std::size_t i = 0; i < id.module_id.size(); ++i) {
    id.module_id[i] = static_cast<std::uint8_t>(i * 17);
  }
  id.sensor = {0xA0, 0xFB, 0x32, 0x0F, 0x0311, 0x15};
  id.storage_capacity_bytes = 32ull << 30;
  id.storage_free_bytes = 31ull << 30;
  id.max_block_size = 2048;
  expect_round_trip(id, true);

  expect_round_trip(ConfigureRequest{SensorConfig{}}, true);
  expect_round_trip(ConfigureRequest{unusual_config()}, true);
  expect_round_trip(ConfigureResponse{unusual_config()}, true);
  expect_round_trip(ReadConfigRequest{}, true);
  expect_round_trip(ReadConfigResponse{SensorConfig{}}, true);

  expect_round_trip(TimeSyncRequest{-123'456'789'012, true}, true);
  expect_round_trip(TimeSyncResponse{1'700'000'000'000'000'000, 0xFFFF'FFFF'0000'0001ull,
                                     0xFFFF'FFFF'0000'0101ull, true},
                    true);

  expect_round_trip(StartRecordingRequest{name(kLongName), 600'000}, true);
  expect_round_trip(StartRecordingRequest{name("a"), 0});
  expect_round_trip(StartRecordingResponse{name(kLongName), 0xDEADBEEF, 1ull << 40, 5}, true);
  expect_round_trip(StopRecordingRequest{}, true);
  expect_round_trip(StopRecordingResponse{true, info(kLongName, 3)}, true);
  expect_round_trip(StopRecordingResponse{false, {}});

  expect_round_trip(StatusRequest{}, true);
  StatusResponse st;
  st.state = ModuleState::kRecording;
  st.flags = kStatusStreaming | kStatusSensorOk | kStatusStorageOk;
  st.recording = name(kLongName);
  st.module_time_us = 0x1'0000'0005ull;
  st.elapsed_ms = 12'345;
  st.imu_samples = 1'234;
  st.mag_samples = 493;
  st.bytes_written = 40'960;
  st.dropped_samples = 2;
  st.sensor_errors = 1;
  st.storage_errors = 7;
  expect_round_trip(st, true);
  expect_round_trip(StatusResponse{});

  expect_round_trip(ListRecordingsRequest{65'000}, true);
  ListRecordingsResponse list;
  list.generation = 99;
  list.total = 20;
  list.first_index = 8;
  list.count = kMaxListEntries;
  for (std::size_t i = 0; i < kMaxListEntries; ++i) {
    std::string n = kLongName;
    n[0] = static_cast<char>('a' + i);
    list.entries[i] = info(n, static_cast<std::uint32_t>(i));
  }
  expect_round_trip(list, true);
  ListRecordingsResponse empty_page;
  empty_page.total = 3;
  empty_page.first_index = 3;
  expect_round_trip(empty_page);

  expect_round_trip(ReadBlockRequest{name(kLongName), 4096, 1u << 20, 4096}, true);
  std::vector<std::uint8_t> data(kMaxBlockDataSize);
  for (std::size_t i = 0; i < data.size(); ++i) data[i] = static_cast<std::uint8_t>(i * 7);
  expect_round_trip(ReadBlockResponse{8192, 8192 + 4096, data}, true);
  expect_round_trip(ReadBlockResponse{100, 100, {}});  // zero-length block: end of file

  expect_round_trip(DeleteRecordingRequest{name(kLongName)}, true);
  expect_round_trip(DeleteRecordingResponse{name("x.bin")});
  expect_round_trip(StreamStartRequest{10, 5'000}, true);
  expect_round_trip(StreamStartResponse{1, 0}, true);
  expect_round_trip(StreamStopRequest{}, true);
  expect_round_trip(StreamStopResponse{77}, true);

  std::vector<std::uint8_t> records(kMaxStreamRecordBytes);
  std::size_t used = 0;
  while (used + rec::kRecordHeaderSize + rec::kImuPayloadSize <= records.size()) {
    used += rec::encode_record(test::sample_imu(1000, static_cast<std::uint32_t>(used)),
                               std::span(records).subspan(used));
  }
  expect_round_trip(StreamSamples{42, std::span(records).first(used)});

  expect_round_trip(ErrorResponse{ErrorCode::kRecordingInProgress, 0x09, 1, 0xABCDEF01}, true);
}

template <class M>
bool encodes(const M& m) {
  std::array<std::uint8_t, M::kMaxPayloadSize + 8> buf{};
  return encode_payload(m, buf).has_value();
}

TEST(Messages, InvalidValuesAreRefusedWhenEncoding) {
  SensorConfig bad = SensorConfig{};
  bad.opr_mode = 0x0C;  // NDOF: version 1 records raw AMG data only
  EXPECT_FALSE(encodes(ConfigureRequest{bad}));
  bad = SensorConfig{};
  bad.imu_period_us = 100;
  EXPECT_FALSE(encodes(ConfigureRequest{bad}));
  bad = SensorConfig{};
  bad.gyr_range = static_cast<bno055::GyrRange>(5);
  EXPECT_FALSE(encodes(ConfigureResponse{bad}));
  EXPECT_FALSE(encodes(StartRecordingRequest{}));  // empty name
  EXPECT_FALSE(encodes(StartRecordingRequest{name("../etc"), 0}));
  EXPECT_FALSE(encodes(StartRecordingRequest{name(".hidden"), 0}));
  EXPECT_FALSE(encodes(ReadBlockRequest{name("a"), 0, 10, 0}));
  EXPECT_FALSE(encodes(ReadBlockRequest{name("a"), 0, 10, kMaxBlockDataSize + 1}));
  EXPECT_FALSE(encodes(ReadBlockResponse{10, 12, std::vector<std::uint8_t>(3)}));  // past EOF
  EXPECT_FALSE(encodes(StreamStartRequest{0, 0}));
  StatusResponse st;
  st.state = ModuleState::kRecording;  // recording without a name
  EXPECT_FALSE(encodes(st));
  st.recording = name("r");
  st.flags = 0x80;
  EXPECT_FALSE(encodes(st));
  ListRecordingsResponse list;
  list.total = 1;
  list.count = 2;
  list.entries[0] = info("a", 1);
  list.entries[1] = info("b", 2);
  EXPECT_FALSE(encodes(list));
  EXPECT_FALSE(encodes(ErrorResponse{ErrorCode::kNone, 1, 1, 0}));
  EXPECT_FALSE(encodes(StopRecordingResponse{false, info("a", 1)}));
}

TEST(Messages, InvalidValuesAreRefusedWhenDecoding) {
  const std::vector<std::uint8_t> bool_two = {0, 0, 0, 0, 0, 0, 0, 0, 2};
  TimeSyncRequest ts;
  EXPECT_EQ(decode_payload(bool_two, ts), DecodeStatus::kInvalidValue);

  const std::vector<std::uint8_t> name_with_slash = {3, 'a', '/', 'b', 0, 0, 0, 0};
  StartRecordingRequest start;
  EXPECT_EQ(decode_payload(name_with_slash, start), DecodeStatus::kInvalidValue);

  std::vector<std::uint8_t> long_name(1 + 40 + 4, 'a');
  long_name[0] = 40;
  EXPECT_EQ(decode_payload(long_name, start), DecodeStatus::kInvalidValue);

  std::vector<std::uint8_t> list = {0, 0, 0, 0, 9, 0, 0, 0, 9};  // count 9 > kMaxListEntries
  list.resize(list.size() + 9 * 49, 'a');
  ListRecordingsResponse page;
  EXPECT_EQ(decode_payload(list, page), DecodeStatus::kInvalidValue);

  EXPECT_EQ(to_error_code(DecodeStatus::kInvalidValue), ErrorCode::kInvalidArgument);
  EXPECT_EQ(to_error_code(DecodeStatus::kTruncated), ErrorCode::kBadPayload);
  EXPECT_EQ(to_error_code(DecodeStatus::kTrailingBytes), ErrorCode::kBadPayload);
}

TEST(Messages, ErrorResponseLayoutIsFrozen) {
  // code, request type, supported version, detail u32 LE — identical in every protocol version.
  std::array<std::uint8_t, ErrorResponse::kMaxPayloadSize> buf{};
  const auto n =
      encode_payload(ErrorResponse{ErrorCode::kUnsupportedVersion, 0x42, 1, 0x04030201}, buf);
  ASSERT_TRUE(n.has_value());
  const std::array<std::uint8_t, 7> expected = {0x02, 0x42, 0x01, 0x01, 0x02, 0x03, 0x04};
  EXPECT_EQ(buf, expected);
  // A newer module's error code still decodes (old hosts show it as unknown).
  const std::array<std::uint8_t, 7> future = {0x63, 0x01, 0x02, 0, 0, 0, 0};
  ErrorResponse e;
  ASSERT_EQ(decode_payload(future, e), DecodeStatus::kOk);
  EXPECT_EQ(static_cast<int>(e.code), 0x63);
  EXPECT_EQ(to_string(e.code), "unknown error");
}

TEST(Messages, DefaultConfigIsThePapersTable1InAmgMode) {
  const SensorConfig c;
  EXPECT_EQ(validate(c), ConfigField::kNone);
  EXPECT_EQ(c.opr_mode, bno055::kOprModeAmg);
  EXPECT_EQ(bno055::gyr_range_dps(c.gyr_range), 500.0);
  EXPECT_EQ(gyr_bandwidth_mhz(c.gyr_bandwidth), 230'000u);
  EXPECT_EQ(bno055::acc_range_g(c.acc_range), 4.0);
  EXPECT_EQ(acc_bandwidth_mhz(c.acc_bandwidth), 250'000u);
  EXPECT_EQ(mag_output_rate_mhz(c.mag_rate), 25'000u);  // chip output rate 25 Hz …
  EXPECT_EQ(c.mag_period_us, 25'000u);                  // … read at 40 Hz
  EXPECT_EQ(c.imu_period_us, 10'000u);                  // gyro + acc at 100 Hz
  // Register values (datasheet §4.3): ACC_Config 0b000_101_01, GYR_Config_0 0b00_001_010,
  // MAG_Config 0b0_00_01_110.
  EXPECT_EQ(acc_config_register(c), 0x15);
  EXPECT_EQ(gyr_config0_register(c), 0x0A);
  EXPECT_EQ(mag_config_register(c), 0x0E);
}

TEST(Messages, CheckRequestHeaderAnswersUnknownTypesAndVersions) {
  FrameHeader h;
  h.type = MessageType::kStatusRequest;
  EXPECT_FALSE(check_request_header(h).has_value());
  for (int t = 0; t < 256; ++t) {
    h.type = static_cast<MessageType>(t);
    const auto e = check_request_header(h);
    EXPECT_EQ(e.has_value(), !(t >= 0x01 && t <= 0x0C)) << t;
    if (e) {
      EXPECT_EQ(e->code, ErrorCode::kUnknownType);
      EXPECT_EQ(e->request_type, t);
    }
  }
  h.type = MessageType::kStatusRequest;
  for (std::uint8_t other : {std::uint8_t{1}, std::uint8_t{3}}) {  // version 1 and a newer one
    h.version = other;
    const auto e = check_request_header(h);
    ASSERT_TRUE(e.has_value());
    EXPECT_EQ(e->code, ErrorCode::kUnsupportedVersion);
    EXPECT_EQ(e->supported_version, 2);
    EXPECT_EQ(e->detail, other);
  }
}

TEST(Messages, ReadBlockFrameWithoutCopyEqualsTheGenericEncoder) {
  std::vector<std::uint8_t> data(1000);
  for (std::size_t i = 0; i < data.size(); ++i) data[i] = static_cast<std::uint8_t>(i ^ 0x5A);
  std::vector<std::uint8_t> a(kMaxEncodedFrameSize);
  std::vector<std::uint8_t> b(kMaxEncodedFrameSize);
  const std::size_t na = encode_read_block_frame(17, 3000, 4000, data, a);
  const std::size_t nb = encode_message(ReadBlockResponse{3000, 4000, data}, 17, b);
  ASSERT_GT(na, 0u);
  a.resize(na);
  b.resize(nb);
  EXPECT_EQ(a, b);
  EXPECT_EQ(encode_read_block_frame(17, 3500, 4000, data, a), 0u);  // past end of file
}

TEST(Messages, FullBlockResponsesExceed97PercentWireEfficiency) {
  // Payload bytes / bytes on the wire for a download in full 4 KiB blocks, worst-case data
  // (no zero bytes: maximum COBS overhead). The request is amortised over a 1 MiB range.
  std::vector<std::uint8_t> data(kMaxBlockDataSize, 0xA5);
  std::vector<std::uint8_t> wire(kMaxEncodedFrameSize);
  const std::size_t n = encode_read_block_frame(1, 0, 1u << 20, data, wire);
  std::vector<std::uint8_t> req(64);
  const std::size_t r =
      encode_message(ReadBlockRequest{name("run-001"), 0, 1u << 20, 4096}, 1, req);
  const double blocks = (1u << 20) / 4096.0;
  const double efficiency = static_cast<double>(data.size()) * blocks /
                            (static_cast<double>(n) * blocks + static_cast<double>(r));
  EXPECT_GE(efficiency, 0.97);
  EXPECT_GE(efficiency, 0.99);  // 4096 / 4132 in the worst case
}

TEST(ResponseCache, ReplaysTheSameBytesForTheSameIdTypeAndPayload) {
  ResponseCache cache;
  const std::vector<std::uint8_t> f1 = {1, 2, 3};
  const std::vector<std::uint8_t> f2 = {4, 5};
  const std::vector<std::uint8_t> name_a = {1, 'A', 0, 0, 0, 0};
  const std::vector<std::uint8_t> name_b = {1, 'B', 0, 0, 0, 0};
  const RequestKey start_a = request_key(MessageType::kStartRecordingRequest, 5, name_a);
  EXPECT_TRUE(cache.find(start_a).empty());
  ASSERT_TRUE(cache.store(start_a, f1));
  ASSERT_TRUE(cache.store(request_key(MessageType::kStopRecordingRequest, 6, {}), f2));
  const auto hit = cache.find(start_a);
  EXPECT_EQ(std::vector<std::uint8_t>(hit.begin(), hit.end()), f1);
  // Same id, other type; same id and type, another payload: new requests, not retries.
  EXPECT_TRUE(cache.find(request_key(MessageType::kStopRecordingRequest, 5, {})).empty());
  EXPECT_TRUE(cache.find(request_key(MessageType::kStartRecordingRequest, 5, name_b)).empty());
  for (std::uint16_t id = 10; id < 10 + kResponseCacheDepth; ++id) {
    cache.store(request_key(MessageType::kDeleteRecordingRequest, id, name_a), f2);
  }
  EXPECT_TRUE(cache.find(start_a).empty());  // evicted (oldest)
  EXPECT_FALSE(cache.store(request_key(MessageType::kTimeSyncRequest, 1, {}),
                           std::vector<std::uint8_t>(kMaxCachedFrameSize + 1)));
  // Every state-changing answer fits.
  EXPECT_LE(max_encoded_frame_size(StopRecordingResponse::kMaxPayloadSize), kMaxCachedFrameSize);
  EXPECT_LE(max_encoded_frame_size(StartRecordingResponse::kMaxPayloadSize), kMaxCachedFrameSize);
  cache.clear();
  EXPECT_TRUE(cache.find(request_key(MessageType::kDeleteRecordingRequest, 10, name_a)).empty());
}

}  // namespace
}  // namespace imurig::fw
