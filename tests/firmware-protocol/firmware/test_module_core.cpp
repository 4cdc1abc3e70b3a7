// The firmware core behind a fake HAL: register sequences, timing of the sampling grid, records,
// batching, the response cache, the 64-bit clock, recovery after a power loss.
#include <gtest/gtest.h>

#include <algorithm>

#include "firmware-protocol/byte_io.hpp"
#include "firmware-protocol/crc32.hpp"
#include "firmware-protocol/crc32c.hpp"
#include "firmware-protocol/firmware/recording_table.hpp"
#include "firmware-protocol/recording_reader.hpp"
#include "tests/firmware-protocol/firmware/fake_board.hpp"

namespace imurig::fw::test {
namespace {

RecordingName name_of(std::string_view s) {
  RecordingName n;
  n.assign(s);
  return n;
}

struct Collected final : rec::RecordVisitor {
  rec::RecordingHeader header;
  std::vector<std::int64_t> imu;
  std::vector<std::int64_t> mag;
  std::vector<rec::EventRecord> events;
  void on_header(const rec::RecordingHeader& h) override { header = h; }
  void on_imu(const rec::ImuRecord&, std::int64_t t) override { imu.push_back(t); }
  void on_mag(const rec::MagRecord&, std::int64_t t) override { mag.push_back(t); }
  void on_event(const rec::EventRecord& e, std::int64_t) override { events.push_back(e); }
};

/// The register writes of the configuration, as (page, register, bytes).
std::vector<std::tuple<int, int, std::vector<std::uint8_t>>> writes_of(const FakeBno& bno) {
  std::vector<std::tuple<int, int, std::vector<std::uint8_t>>> w;
  for (const Transfer& t : bno.writes()) w.emplace_back(t.page, t.reg, t.bytes);
  return w;
}

TEST(FirmwareModule, ConfiguresTheBno055ThroughItsRegistersWithTheDatasheetDelays) {
  FakeBoard b;
  b.boot();
  b.run_for(100'000);
  EXPECT_TRUE(b.module->sensor_ok());
  using W = std::tuple<int, int, std::vector<std::uint8_t>>;
  const std::vector<W> expected = {
      {0, 0x07, {0x00}},              // PAGE_ID 0
      {0, 0x3D, {0x00}},              // OPR_MODE CONFIG
      {0, 0x3E, {0x00}},              // PWR_MODE normal
      {0, 0x07, {0x01}},              // PAGE_ID 1 (logged on the page it was written from)
      {1, 0x08, {0x15, 0x0E, 0x0A}},  // ACC 4 g 250 Hz, MAG 25 Hz regular, GYR 500 °/s 230 Hz
      {1, 0x07, {0x00}},              // PAGE_ID 0
      {0, 0x3B, {0x00}},              // UNIT_SEL m/s², °/s, °C
      {0, 0x3D, {0x07}},              // OPR_MODE AMG
  };
  EXPECT_EQ(writes_of(b.bno), expected);
  const auto w = b.bno.writes();
  // CONFIG → (19 ms) → next write; AMG → (7 ms) → read-back.
  EXPECT_GE(w[2].time - w[1].time, 19'000u);
  const Transfer& amg = w.back();
  const auto readback = std::find_if(b.bno.log.begin(), b.bno.log.end(), [&](const Transfer& t) {
    return !t.write && t.time > amg.time && t.reg == 0x3B;
  });
  ASSERT_NE(readback, b.bno.log.end());
  EXPECT_GE(readback->time - amg.time, 7'000u);
  EXPECT_EQ(b.bno.page1[0x08], 0x15);
  EXPECT_EQ(b.bno.page0[0x3D], 0x07);
}

TEST(FirmwareModule, ProbeRetriesThroughThePowerOnReset) {
  FakeBoard b;
  b.bno.ready_at = 650'000;
  b.boot();
  b.run_for(600'000);
  EXPECT_FALSE(b.module->sensor_ok());
  const auto st = b.call<StatusResponse>(StatusRequest{}, 1);
  ASSERT_TRUE(st);  // commands are answered while the chip boots
  EXPECT_EQ(st->flags & kStatusSensorOk, 0);
  b.run_for(200'000);
  EXPECT_TRUE(b.module->sensor_ok());
  EXPECT_EQ(b.module->status().sensor_errors, 0u);
}

TEST(FirmwareModule, AWrongChipIdFailsTheProbe) {
  FakeBoard b;
  b.bno.page0[0] = 0x00;
  b.boot();
  b.run_for(1'200'000);
  EXPECT_FALSE(b.module->sensor_ok());
  StartRecordingRequest start;
  start.name = name_of("x");
  EXPECT_FALSE(b.call<StartRecordingResponse>(start, 5));
  ASSERT_TRUE(b.error_of_last());
  EXPECT_EQ(b.error_of_last()->code, ErrorCode::kSensorError);
}

TEST(FirmwareModule, ConfigurationFailsWhenTheChipStopsAnsweringOrIgnoresAWrite) {
  FakeBoard b;
  b.boot();
  b.run_for(100'000);
  ASSERT_TRUE(b.module->sensor_ok());
  SensorConfig c;
  c.gyr_range = bno055::GyrRange::k2000;
  b.bno.ignore_config_writes = true;  // the read-back of page 1 differs
  EXPECT_FALSE(b.call<ConfigureResponse>(ConfigureRequest{c}, 8));
  ASSERT_TRUE(b.error_of_last());
  EXPECT_EQ(b.error_of_last()->code, ErrorCode::kSensorError);
  EXPECT_EQ(b.error_of_last()->detail,
            static_cast<std::uint32_t>(Bno055Driver::Failure::kReadBack));
  b.bno.ignore_config_writes = false;
  b.bno.responding = false;
  EXPECT_FALSE(b.call<ConfigureResponse>(ConfigureRequest{c}, 9, 1'500'000));  // 1 s probe
  ASSERT_TRUE(b.error_of_last());
  EXPECT_EQ(b.error_of_last()->code, ErrorCode::kSensorError);
  EXPECT_EQ(b.module->active_config(), SensorConfig{});  // the previous one stays
  EXPECT_FALSE(b.module->sensor_ok());
}

/// Records `ms` with the default configuration and returns the file.
std::vector<std::uint8_t> record(FakeBoard& b, std::string_view name, std::uint32_t ms,
                                 std::uint16_t id) {
  StartRecordingRequest start;
  start.name = name_of(name);
  start.duration_ms = ms;
  EXPECT_TRUE(b.call<StartRecordingResponse>(start, id));
  b.run_for(ms * 1000 + 200'000);
  EXPECT_FALSE(b.module->recording());
  return b.storage.files.at(std::string(data_file_name(1).view()));
}

TEST(FirmwareModule, SamplesOnTheExactGridAndRecordsOnlyChangedMagnetometerSamples) {
  FakeBoard b;
  b.boot();
  b.run_for(100'000);
  b.bno.set_triad(0x0E, 10, 20, 30);  // the magnetometer never changes
  const std::vector<std::uint8_t> file = record(b, "grid", 1000, 1);
  Collected c;
  const rec::ReadReport r = rec::read_recording(file, c);
  EXPECT_TRUE(r.complete());
  ASSERT_EQ(c.imu.size(), 100u);
  for (std::size_t k = 0; k < c.imu.size(); ++k) {
    EXPECT_EQ(c.imu[k], static_cast<std::int64_t>(c.header.start_time_us + k * 10'000));
  }
  EXPECT_EQ(c.mag.size(), 1u);           // unchanged reads are not recorded
  EXPECT_EQ(b.bno.mag_reads, 100 + 20);  // every burst covers it; 20 extra reads at 25/75 ms
  const auto st = b.module->status();
  EXPECT_EQ(st.imu_samples, 100u);
  EXPECT_EQ(st.mag_samples, 1u);
  EXPECT_EQ(st.bytes_written, file.size());
}

TEST(FirmwareModule, ALateInterruptSkipsSlotsAndReportsThem) {
  FakeBoard b;
  b.boot();
  b.run_for(100'000);
  StartRecordingRequest start;
  start.name = name_of("late");
  start.duration_ms = 1000;
  ASSERT_TRUE(b.call<StartRecordingResponse>(start, 1));
  b.run_for(300'000);
  b.block_interrupt = true;  // e.g. a higher-priority interrupt for 35 ms
  b.run_for(35'000);
  b.block_interrupt = false;
  b.run_for(900'000);
  Collected c;
  const rec::ReadReport r =
      rec::read_recording(b.storage.files.at(std::string(data_file_name(1).view())), c);
  EXPECT_TRUE(r.complete());
  // 35 ms hold 3 or 4 slots: the newest is taken late, the others are reported dropped.
  EXPECT_GE(r.dropped_imu_samples, 2u);
  EXPECT_LE(r.dropped_imu_samples, 3u);
  EXPECT_EQ(c.imu.size() + r.dropped_imu_samples, 100u);
  // The sampler came late, storage did not lag: counted apart (PROTOCOL.md §3.9).
  EXPECT_EQ(b.module->status().missed_samples, r.dropped_imu_samples);
  EXPECT_EQ(b.module->status().dropped_samples, 0u);
  ASSERT_EQ(c.events.size(), 1u);
  EXPECT_EQ(c.events[0].kind, rec::EventKind::kImuSamplesDropped);
}

TEST(FirmwareModule, DownloadBlocksAreBatchedIntoLargeWrites) {
  FakeBoard b;
  b.boot();
  b.run_for(100'000);
  const std::vector<std::uint8_t> file = record(b, "big", 5000, 1);
  ASSERT_GE(file.size(), 8192u);
  b.frames.clear();
  const int writes_before = b.link.writes;
  ReadBlockRequest rb;
  rb.name = name_of("big");
  rb.offset = 0;
  rb.length = 8192;
  rb.block_size = 512;
  b.send(rb, 2);
  b.run_for(50'000);
  ASSERT_EQ(b.frames.size(), 16u);
  std::vector<std::uint8_t> got;
  for (const auto& f : b.frames) {
    ReadBlockResponse blk;
    ASSERT_EQ(decode_message(f.view(), blk), DecodeStatus::kOk);
    EXPECT_EQ(blk.offset, got.size());
    got.insert(got.end(), blk.data.begin(), blk.data.end());
  }
  EXPECT_TRUE(std::equal(got.begin(), got.end(), file.begin()));
  EXPECT_LE(b.link.writes - writes_before, 2);  // 16 frames of ~530 bytes in ≤ 2 writes
}

TEST(FirmwareModule, RetriedConfigureIsAnsweredFromTheCacheWithoutTouchingTheChip) {
  FakeBoard b;
  b.boot();
  b.run_for(100'000);
  SensorConfig c;
  c.acc_range = bno055::AccRange::k8g;
  ASSERT_TRUE(b.call<ConfigureResponse>(ConfigureRequest{c}, 42));
  const std::vector<std::uint8_t> first = b.last->payload;
  const std::size_t transfers = b.bno.log.size();
  ASSERT_TRUE(b.call<ConfigureResponse>(ConfigureRequest{c}, 42));
  EXPECT_EQ(b.last->payload, first);
  EXPECT_EQ(b.bno.log.size(), transfers);
  ASSERT_TRUE(b.call<ConfigureResponse>(ConfigureRequest{c}, 43));  // a new request executes
  EXPECT_GT(b.bno.log.size(), transfers);
}

TEST(FirmwareModule, UnknownTypesAndOtherVersionsGetClearErrors) {
  FakeBoard b;
  b.boot();
  b.run_for(100'000);
  std::vector<std::uint8_t> f(64);
  FrameHeader h;
  h.type = static_cast<MessageType>(0x33);
  h.request_id = 5;
  f.resize(encode_frame(h, {}, {}, f));
  b.link.rx.insert(b.link.rx.end(), f.begin(), f.end());
  h.version = 3;
  h.type = MessageType::kStatusRequest;
  h.request_id = 6;
  f.resize(64);
  f.resize(encode_frame(h, {}, {}, f));
  b.link.rx.insert(b.link.rx.end(), f.begin(), f.end());
  b.run_for(10'000);
  ASSERT_EQ(b.frames.size(), 2u);
  ErrorResponse e;
  ASSERT_EQ(decode_message(b.frames[0].view(), e), DecodeStatus::kOk);
  EXPECT_EQ(e.code, ErrorCode::kUnknownType);
  EXPECT_EQ(e.request_type, 0x33);
  ASSERT_EQ(decode_message(b.frames[1].view(), e), DecodeStatus::kOk);
  EXPECT_EQ(e.code, ErrorCode::kUnsupportedVersion);
  EXPECT_EQ(e.detail, 3u);
}

TEST(FirmwareModule, TheModuleClockExtendsAcrossThe32BitWrap) {
  FakeBoard b(0xFFFF'FFFFu - 250'000);  // the recording starts ~150 ms before the wrap
  b.boot();
  b.run_for(100'000);
  StartRecordingRequest start;
  start.name = name_of("wrap");
  start.duration_ms = 200;
  ASSERT_TRUE(b.call<StartRecordingResponse>(start, 1));
  b.run_for(300'000);
  EXPECT_GT(b.module->now_us64(), 1ull << 32);
  Collected c;
  const rec::ReadReport r =
      rec::read_recording(b.storage.files.at(std::string(data_file_name(1).view())), c);
  EXPECT_TRUE(r.complete());
  ASSERT_EQ(c.imu.size(), 20u);
  EXPECT_LT(c.header.start_time_us, 1ull << 32);
  EXPECT_GT(c.imu.back(), static_cast<std::int64_t>(1ull << 32));
  for (std::size_t k = 1; k < c.imu.size(); ++k) EXPECT_EQ(c.imu[k] - c.imu[k - 1], 10'000);
}

TEST(FirmwareModule, APowerLossLeavesARecoverableFileListedAsInterrupted) {
  FakeBoard b;
  b.boot();
  b.run_for(100'000);
  StartRecordingRequest start;
  start.name = name_of("lost");
  ASSERT_TRUE(b.call<StartRecordingResponse>(start, 1));
  b.run_for(2'500'000);
  const std::string file = std::string(data_file_name(1).view());
  // A torn sector beyond the last sync: the card holds garbage there.
  b.reset();
  b.storage.files[file].resize(b.storage.files[file].size() + 512, 0xA5);
  b.run_for(200'000);
  const auto list = b.call<ListRecordingsResponse>(ListRecordingsRequest{}, 2);
  ASSERT_TRUE(list);
  ASSERT_EQ(list->count, 1);
  const RecordingInfo& info = list->entries[0];
  EXPECT_EQ(info.name, name_of("lost"));
  EXPECT_EQ(info.flags, kRecordingInterrupted);
  const std::vector<std::uint8_t>& bytes = b.storage.files[file];
  ASSERT_EQ(info.size_bytes, bytes.size() - 512);  // cut back to its valid blocks
  EXPECT_EQ(info.crc32c, crc32c(std::span(bytes).first(info.size_bytes)));
  Collected c;
  const rec::ReadReport r = rec::read_recording(std::span(bytes).first(info.size_bytes), c);
  EXPECT_EQ(r.blocks_bad, 0u);
  EXPECT_EQ(info.imu_samples, c.imu.size());
  EXPECT_GE(c.imu.size(), 100u);  // synced every second
  // The summary survives the next boot.
  b.reset();
  b.run_for(100'000);
  const auto again = b.call<ListRecordingsResponse>(ListRecordingsRequest{}, 3);
  ASSERT_TRUE(again);
  EXPECT_EQ(again->entries[0], info);
}

TEST(FirmwareModule, AVersion1SummaryIsReScannedAndListedWithTheCrc32c) {
  // A card written by a firmware whose summary held a plain CRC-32 (summary version 1): the module
  // does not list that value as the file check value (PROTOCOL.md §3.10), it scans the file again.
  FakeBoard b;
  b.boot();
  b.run_for(100'000);
  StartRecordingRequest start;
  start.name = name_of("old");
  start.duration_ms = 1500;
  ASSERT_TRUE(b.call<StartRecordingResponse>(start, 1));
  b.run_for(2'000'000);
  const std::vector<std::uint8_t> bytes = b.storage.files.at(std::string(data_file_name(1).view()));
  std::vector<std::uint8_t>& inf = b.storage.files.at(std::string(info_file_name(1).view()));
  ASSERT_EQ(inf.size(), 30u);  // 26 bytes of fields, the 3-character name, its length
  // Version byte 1 and the CRC-32 of the file where the check value sits, re-sealed.
  inf[4] = 1;
  store_u32(inf.data() + 18, crc32(bytes));
  store_u32(inf.data() + inf.size() - 4, crc32(std::span(inf).first(inf.size() - 4)));
  b.reset();
  b.run_for(300'000);
  const auto list = b.call<ListRecordingsResponse>(ListRecordingsRequest{}, 2);
  ASSERT_TRUE(list);
  ASSERT_EQ(list->count, 1);
  EXPECT_EQ(list->entries[0].size_bytes, bytes.size());
  EXPECT_EQ(list->entries[0].flags, 0);  // complete: the scan found the final block
  EXPECT_EQ(list->entries[0].crc32c, crc32c(bytes));
  EXPECT_NE(list->entries[0].crc32c, crc32(bytes));
}

TEST(FirmwareModule, SummaryFilesRoundTrip) {
  RecordingInfo info;
  info.name = name_of("run_3.a-b");
  info.size_bytes = 1'300'000;
  info.imu_samples = 60'000;
  info.mag_samples = 15'000;
  info.crc32c = 0xDEADBEEF;
  info.flags = kRecordingInterrupted;
  std::array<std::uint8_t, kInfoMaxSize> bytes{};
  const std::size_t n = encode_info(info, bytes);
  ASSERT_GT(n, 0u);
  RecordingInfo back;
  ASSERT_TRUE(decode_info(std::span(bytes).first(n), back));
  EXPECT_EQ(back, info);
  bytes[7] ^= 1;
  EXPECT_FALSE(decode_info(std::span(bytes).first(n), back));
  std::uint32_t number = 0;
  EXPECT_EQ(data_file_name(12).view(), "R0000012.IMR");
  EXPECT_TRUE(parse_data_file_name("R0000012.IMR", number));
  EXPECT_EQ(number, 12u);
  EXPECT_FALSE(parse_data_file_name("R0000012.INF", number));
  EXPECT_FALSE(parse_data_file_name("X0000012.IMR", number));
}

}  // namespace
}  // namespace imurig::fw::test
