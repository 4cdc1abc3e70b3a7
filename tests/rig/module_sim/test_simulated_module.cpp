// The simulated module (rig/sim/module/): the firmware core on simulated hardware, driven with
// raw protocol frames through a MemoryPipe on virtual time.
#include <gtest/gtest.h>

#include <algorithm>
#include <filesystem>
#include <string>

#include "estimators/types.hpp"
#include "rig/sim/module/simulated_module.hpp"
#include "rig/transport/memory_pipe.hpp"
#include "tests/rig/module_sim/module_test_link.hpp"

namespace imurig::sim::test {
namespace {

namespace fs = std::filesystem;

constexpr auto kBoot = 1200ms;  // BNO055 power-on reset (650 ms) + configuration + card scan

fw::RecordingName name_of(const std::string& s) {
  fw::RecordingName n;
  n.assign(s);
  return n;
}

fw::StartRecordingRequest start_request(const std::string& name, std::uint32_t duration_ms) {
  fw::StartRecordingRequest r;
  r.name = name_of(name);
  r.duration_ms = duration_ms;
  return r;
}

class SimulatedModuleTest : public ::testing::Test {
 protected:
  void SetUp() override {
    rig::set_time_mode(rig::TimeMode::kVirtual);
    const auto* info = ::testing::UnitTest::GetInstance()->current_test_info();
    dir_ = fs::temp_directory_path() /
           (std::string("imurig_module_sim_") + info->name() + "_" + std::to_string(::getpid()));
    fs::remove_all(dir_);
  }
  void TearDown() override {
    link_.reset();
    module_.reset();
    pipe_.reset();
    fs::remove_all(dir_);
  }

  SimulatedModuleConfig config() const {
    SimulatedModuleConfig c;
    c.storage_dir = dir_;
    c.seed = 7;
    return c;
  }

  void make(SimulatedModuleConfig c, rig::PipeConfig p = {}) {
    pipe_ = std::make_unique<rig::MemoryPipe>(loop_, p);
    module_ = std::make_unique<SimulatedModule>(loop_, pipe_->device_end(), std::move(c));
    link_ = std::make_unique<ModuleTestLink>(loop_, pipe_->host_end());
  }

  void boot(SimulatedModuleConfig c, rig::PipeConfig p = {}) {
    make(std::move(c), p);
    module_->start();
    loop_.run_for(kBoot);
  }

  /// Records `seconds` (with a duration, so the module stops itself) and returns the listing.
  fw::RecordingInfo record(const std::string& name, double seconds) {
    const auto ms = static_cast<std::uint32_t>(seconds * 1000.0);
    EXPECT_TRUE(link_->call<fw::StartRecordingResponse>(start_request(name, ms)));
    loop_.run_for(std::chrono::milliseconds(ms) + 300ms);
    const auto info = link_->find(name);
    EXPECT_TRUE(info.has_value()) << name;
    return info.value_or(fw::RecordingInfo{});
  }

  std::vector<std::uint8_t> pull(const fw::RecordingInfo& info, std::uint16_t block = 4096) {
    std::vector<std::uint8_t> file =
        link_->download(std::string(info.name.view()), info.size_bytes, block);
    EXPECT_EQ(file.size(), info.size_bytes);
    EXPECT_EQ(crc_of(file), info.crc32c);
    return file;
  }

  rig::EventLoop loop_;
  fs::path dir_;
  std::unique_ptr<rig::MemoryPipe> pipe_;
  std::unique_ptr<SimulatedModule> module_;
  std::unique_ptr<ModuleTestLink> link_;
};

/// Every sample lies on the period grid from the header's start, in order, without gaps.
void expect_on_grid(const DecodedFile& d, std::size_t expected, std::int64_t period_us = 10'000) {
  ASSERT_EQ(d.imu_us.size(), expected);
  const auto start = static_cast<std::int64_t>(d.header.start_time_us);
  for (std::size_t k = 0; k < d.imu_us.size(); ++k) {
    ASSERT_EQ(d.imu_us[k], start + static_cast<std::int64_t>(k) * period_us) << "sample " << k;
  }
}

TEST_F(SimulatedModuleTest, BootsProbesAndConfiguresTheChipThroughItsRegisters) {
  boot(config());
  const auto id = link_->call<fw::IdentifyResponse>(fw::IdentifyRequest{});
  ASSERT_TRUE(id);
  EXPECT_EQ(id->sensor.chip_id, 0xA0);
  EXPECT_EQ(id->sensor.acc_id, 0xFB);
  EXPECT_EQ(id->sensor.mag_id, 0x32);
  EXPECT_EQ(id->sensor.gyr_id, 0x0F);
  EXPECT_EQ(id->storage_capacity_bytes, 256ull << 20);
  EXPECT_GT(id->storage_free_bytes, 0u);
  EXPECT_EQ(id->max_block_size, 4096);

  const auto cfg = link_->call<fw::ReadConfigResponse>(fw::ReadConfigRequest{});
  ASSERT_TRUE(cfg);
  EXPECT_EQ(cfg->config, fw::SensorConfig{});  // the paper's Table 1 in AMG mode
  const auto st = link_->call<fw::StatusResponse>(fw::StatusRequest{});
  ASSERT_TRUE(st);
  EXPECT_EQ(st->flags, fw::kStatusSensorOk | fw::kStatusStorageOk);
  EXPECT_EQ(st->sensor_errors, 0u);

  fw::SensorConfig wide;
  wide.gyr_range = fw::bno055::GyrRange::k1000;
  wide.acc_range = fw::bno055::AccRange::k8g;
  wide.mag_rate = fw::MagOutputRate::k30Hz;
  const auto applied = link_->call<fw::ConfigureResponse>(fw::ConfigureRequest{wide}, 1s);
  ASSERT_TRUE(applied);
  EXPECT_EQ(applied->config, wide);
  EXPECT_EQ(link_->call<fw::ReadConfigResponse>(fw::ReadConfigRequest{})->config, wide);

  // An out-of-range field (the encoder refuses it, so the payload is forged).
  fw::SensorConfig bad;
  bad.imu_period_us = 1;
  std::array<std::uint8_t, fw::kSensorConfigWireSize> payload{};
  fw::ByteWriter w(payload);
  fw::write_sensor_config(w, bad);
  std::vector<std::uint8_t> frame(fw::max_encoded_frame_size(payload.size()));
  frame.resize(fw::encode_frame(fw::MessageType::kConfigureRequest, 500, payload, frame));
  link_->send_bytes(frame);
  const auto refused = link_->wait_frame(500);
  ASSERT_TRUE(refused);
  fw::ErrorResponse e;
  ASSERT_EQ(fw::decode_message(refused->view(), e), fw::DecodeStatus::kOk);
  EXPECT_EQ(e.code, fw::ErrorCode::kInvalidArgument);
  EXPECT_EQ(e.detail, static_cast<std::uint32_t>(fw::ConfigField::kImuPeriod));
  EXPECT_EQ(link_->call<fw::ReadConfigResponse>(fw::ReadConfigRequest{})->config, wide);
}

TEST_F(SimulatedModuleTest, GyroRangeRegisterTakesEffect) {
  // The table turns at 720 °/s from t = 0: beyond ±500 °/s (8000 counts), within ±1000 °/s.
  const ScriptedProfile spin({ProfilePhase::rotate_for(720.0 * kDegToRad, 100.0)}, 1e6 * kDegToRad);
  SimulatedModuleConfig c = config();
  c.table = &spin;
  boot(c);
  auto max_gyr_z = [](const DecodedFile& d) {
    int m = 0;
    for (const auto& r : d.imu) m = std::max(m, std::abs(static_cast<int>(r.gyr[2])));
    return m;
  };
  const DecodedFile narrow = decode_file(pull(record("narrow", 1.0)));
  EXPECT_EQ(max_gyr_z(narrow), 500 * 16);  // saturated at the register range

  fw::SensorConfig wide;
  wide.gyr_range = fw::bno055::GyrRange::k1000;
  ASSERT_TRUE(link_->call<fw::ConfigureResponse>(fw::ConfigureRequest{wide}, 1s));
  const DecodedFile w = decode_file(pull(record("wide", 1.0)));
  EXPECT_EQ(w.header.config, wide);
  EXPECT_NEAR(max_gyr_z(w), 720 * 16, 40);  // the true rate, no longer clipped
}

TEST_F(SimulatedModuleTest, WrongChipIdGivesSensorError) {
  SimulatedModuleConfig c = config();
  c.sensor_chip_id = 0xA1;  // not a BNO055
  boot(c);
  const auto id = link_->call<fw::IdentifyResponse>(fw::IdentifyRequest{});
  ASSERT_TRUE(id);
  EXPECT_EQ(id->sensor.chip_id, 0xA1);
  const auto st = link_->call<fw::StatusResponse>(fw::StatusRequest{});
  ASSERT_TRUE(st);
  EXPECT_EQ(st->flags & fw::kStatusSensorOk, 0);
  EXPECT_GE(st->sensor_errors, 1u);
  EXPECT_EQ(link_->error_of(start_request("x", 1000)), fw::ErrorCode::kSensorError);
  EXPECT_EQ(link_->error_of(fw::StreamStartRequest{}), fw::ErrorCode::kSensorError);
}

TEST_F(SimulatedModuleTest, RecordingDecodesToSamplesOnTheTenMillisecondGrid) {
  boot(config());
  const fw::RecordingInfo info = record("grid", 10.0);
  EXPECT_EQ(info.flags, 0);
  EXPECT_EQ(info.imu_samples, 1000u);
  EXPECT_EQ(info.size_bytes % 512, 0u);
  const DecodedFile d = decode_file(pull(info));
  EXPECT_TRUE(d.report.complete());
  EXPECT_EQ(d.header.name, name_of("grid"));
  EXPECT_EQ(d.header.duration_ms, 10'000u);
  expect_on_grid(d, 1000);
  // Magnetometer reads on the 25 ms grid (paper profile: a fresh sample at every 40 Hz read),
  // temperature on the 1 s grid.
  const auto start = static_cast<std::int64_t>(d.header.start_time_us);
  ASSERT_EQ(d.mag_us.size(), 400u);
  for (std::size_t j = 0; j < d.mag_us.size(); ++j) {
    EXPECT_EQ(d.mag_us[j], start + static_cast<std::int64_t>(j) * 25'000);
  }
  EXPECT_EQ(d.temp_us.size(), 10u);
  EXPECT_EQ(info.mag_samples, 400u);
  EXPECT_TRUE(d.events.empty());
  // At rest chip up: +g on z (specific force), 981 counts on average.
  double acc_z = 0.0;
  for (const auto& r : d.imu) acc_z += r.acc[2];
  EXPECT_NEAR(acc_z / static_cast<double>(d.imu.size()), 981.0, 0.5);
}

TEST_F(SimulatedModuleTest, SamplesStayOnTheGridDuringADownloadAndSdWriteSpikes) {
  SimulatedModuleConfig c = config();
  c.costs.storage_spike_probability = 0.05;  // seeded spikes up to 150 ms
  boot(c);
  const fw::RecordingInfo old = record("old", 20.0);
  const std::vector<std::uint8_t> reference = pull(old);
  module_->clear_sample_log();

  ASSERT_TRUE(link_->call<fw::StartRecordingResponse>(start_request("busy", 30'000)));
  int downloads = 0;
  const auto end = rig::RigClock::now() + 30s;
  while (rig::RigClock::now() + 2s < end) {
    module_->inject_storage_spike(150ms);
    const auto block = static_cast<std::uint16_t>(downloads % 2 == 1 ? 512 : 4096);
    const std::vector<std::uint8_t> again = link_->download("old", old.size_bytes, block);
    ASSERT_EQ(again, reference) << "download " << downloads;
    ++downloads;
    loop_.run_for(1s);
  }
  loop_.run_until([] { return false; }, end + 500ms);
  EXPECT_GE(downloads, 3);

  const SamplingStats s = module_->sampling_stats();
  EXPECT_EQ(s.imu_samples, 3000u);
  EXPECT_EQ(s.missed_slots, 0u);
  EXPECT_EQ(s.late_over_1ms, 0u);
  EXPECT_LE(s.max_lateness_us, 1000);
  EXPECT_GE(module_->storage_stats().spikes, static_cast<std::uint64_t>(downloads));

  const auto info = link_->find("busy");
  ASSERT_TRUE(info);
  const DecodedFile d = decode_file(pull(*info));
  EXPECT_TRUE(d.report.complete());
  EXPECT_EQ(d.report.dropped_imu_samples, 0u);
  expect_on_grid(d, 3000);
  const auto st = link_->call<fw::StatusResponse>(fw::StatusRequest{});
  ASSERT_TRUE(st);
  EXPECT_EQ(st->dropped_samples, 0u);
}

TEST_F(SimulatedModuleTest, WithoutTheTimerInterruptAnSdSpikeDelaysSamples) {
  // Why the Due samples in its timer interrupt: a cooperative loop keeps the grid while every
  // slice fits the slack, but a 150 ms SD write blocks it.
  SimulatedModuleConfig c = config();
  c.sampling = SamplingContext::kMainLoop;
  boot(c);
  ASSERT_TRUE(link_->call<fw::StartRecordingResponse>(start_request("coop", 5000)));
  loop_.run_for(2s);
  EXPECT_EQ(module_->sampling_stats().late_over_1ms, 0u);
  EXPECT_LE(module_->sampling_stats().max_lateness_us, 1000);
  module_->inject_storage_spike(150ms);
  loop_.run_for(4s);
  // The sampler skips the slots it missed (≈ 15 in 150 ms) and takes the newest one late.
  const SamplingStats s = module_->sampling_stats();
  EXPECT_GE(s.missed_slots, 13u);
  EXPECT_GE(s.late_over_1ms, 1u);
  EXPECT_GT(s.max_lateness_us, 1000);
  const DecodedFile d = decode_file(pull(*link_->find("coop")));
  EXPECT_EQ(d.report.dropped_imu_samples, s.missed_slots);  // the gap is reported in the file
  EXPECT_EQ(d.imu_us.size() + s.missed_slots, 500u);
}

TEST_F(SimulatedModuleTest, ResetDuringRecordingKeepsTheFileReadableUpToTheLastSync) {
  boot(config());
  const auto started = link_->call<fw::StartRecordingResponse>(start_request("cut", 0));
  ASSERT_TRUE(started);
  loop_.run_for(5350ms);
  const std::uint64_t reset_us = module_->module_time_us();
  module_->power_cycle(100ms);
  loop_.run_for(100ms + kBoot);

  const auto st = link_->call<fw::StatusResponse>(fw::StatusRequest{});
  ASSERT_TRUE(st);
  EXPECT_EQ(st->state, fw::ModuleState::kIdle);
  const auto info = link_->find("cut");
  ASSERT_TRUE(info);
  EXPECT_EQ(info->flags, fw::kRecordingInterrupted);  // the loss is reported
  EXPECT_EQ(info->size_bytes % 512, 0u);

  const DecodedFile d = decode_file(pull(*info));
  EXPECT_EQ(d.report.file, fw::rec::FileStatus::kOk);
  EXPECT_FALSE(d.report.closed);
  EXPECT_EQ(d.report.blocks_bad, 0u);  // nothing after the reset is garbage
  EXPECT_EQ(d.report.trailing_bytes, 0u);
  EXPECT_EQ(d.report.malformed_records, 0u);
  EXPECT_EQ(d.imu_us.size(), info->imu_samples);
  // Synced once per second, blocks of ~27 samples: at most ~1.3 s of the 5.35 s are lost.
  EXPECT_GE(d.imu_us.size(), 400u);
  EXPECT_LT(d.imu_us.size(), 536u);
  expect_on_grid(d, d.imu_us.size());
  EXPECT_LT(static_cast<std::uint64_t>(d.imu_us.back()), reset_us);

  // The module records again after the reset; both files are listed.
  const fw::RecordingInfo next = record("after", 1.0);
  EXPECT_EQ(next.flags, 0);
  EXPECT_EQ(link_->list().size(), 2u);
}

TEST_F(SimulatedModuleTest, RecordingAcrossThe32BitTickWrapDecodesMonotonic) {
  SimulatedModuleConfig c = config();
  c.start_tick = static_cast<std::uint32_t>((1ull << 32) - 11'200'000);  // boot, then 10 s
  boot(c);
  const fw::RecordingInfo info = record("wrap", 20.0);
  const DecodedFile d = decode_file(pull(info));
  EXPECT_TRUE(d.report.complete());
  EXPECT_LT(d.header.start_time_us, 1ull << 32);
  EXPECT_GT(d.header.start_time_us, (1ull << 32) - 10'100'000);
  expect_on_grid(d, 2000);
  EXPECT_GT(d.imu_us.back(), static_cast<std::int64_t>(1ull << 32));
  EXPECT_TRUE(std::is_sorted(d.mag_us.begin(), d.mag_us.end()));
  const auto st = link_->call<fw::StatusResponse>(fw::StatusRequest{});
  ASSERT_TRUE(st);
  EXPECT_GT(st->module_time_us, 1ull << 32);
}

TEST_F(SimulatedModuleTest, StorageFullIsAClearError) {
  boot(config());
  module_->set_storage_full(true);
  EXPECT_EQ(link_->error_of(start_request("big", 0)), fw::ErrorCode::kStorageFull);
  const auto st = link_->call<fw::StatusResponse>(fw::StatusRequest{});
  ASSERT_TRUE(st);
  EXPECT_EQ(st->state, fw::ModuleState::kIdle);
  EXPECT_EQ(st->flags & fw::kStatusStorageOk, 0);
  EXPECT_GE(st->storage_errors, 1u);
  EXPECT_EQ(link_->call<fw::IdentifyResponse>(fw::IdentifyRequest{})->storage_free_bytes, 0u);
}

TEST_F(SimulatedModuleTest, StorageFillingUpEndsTheRecordingWithAReadableFile) {
  boot(config());
  ASSERT_TRUE(link_->call<fw::StartRecordingResponse>(start_request("fill", 0)));
  loop_.run_for(3s);
  module_->set_storage_full(true);
  loop_.run_for(2s);
  const auto st = link_->call<fw::StatusResponse>(fw::StatusRequest{});
  ASSERT_TRUE(st);
  EXPECT_EQ(st->state, fw::ModuleState::kIdle);
  EXPECT_EQ(st->flags & fw::kStatusStorageOk, 0);
  EXPECT_GE(st->storage_errors, 1u);
  const auto info = link_->find("fill");
  ASSERT_TRUE(info);
  EXPECT_EQ(info->flags, fw::kRecordingInterrupted);
  module_->set_storage_full(false);
  const DecodedFile d = decode_file(pull(*info));
  EXPECT_EQ(d.report.blocks_bad, 0u);
  EXPECT_GE(d.imu_us.size(), 250u);
  expect_on_grid(d, d.imu_us.size());
}

TEST_F(SimulatedModuleTest, SensorNotRespondingIsReportedAndRecorded) {
  boot(config());
  ASSERT_TRUE(link_->call<fw::StartRecordingResponse>(start_request("deaf", 0)));
  loop_.run_for(2s);
  module_->set_sensor_responding(false);
  loop_.run_for(1s);
  auto st = link_->call<fw::StatusResponse>(fw::StatusRequest{});
  ASSERT_TRUE(st);
  EXPECT_EQ(st->flags & fw::kStatusSensorOk, 0);
  EXPECT_GE(st->sensor_errors, 100u);
  module_->set_sensor_responding(true);
  loop_.run_for(1s);
  st = link_->call<fw::StatusResponse>(fw::StatusRequest{});
  EXPECT_NE(st->flags & fw::kStatusSensorOk, 0);
  const auto stop = link_->call<fw::StopRecordingResponse>(fw::StopRecordingRequest{}, 1s);
  ASSERT_TRUE(stop);
  EXPECT_TRUE(stop->was_recording);
  const DecodedFile d = decode_file(pull(stop->recording));
  EXPECT_TRUE(d.report.complete());
  EXPECT_GE(d.report.sensor_read_errors, 100u);  // the gap is in the file, as events
  EXPECT_LT(d.imu_us.size(), 320u);
  EXPECT_GT(d.imu_us.size(), 280u);
}

TEST_F(SimulatedModuleTest, SensorMissingAtBootIsAnErrorStatus) {
  make(config());
  module_->set_sensor_responding(false);
  module_->start();
  loop_.run_for(kBoot + 500ms);
  const auto st = link_->call<fw::StatusResponse>(fw::StatusRequest{});
  ASSERT_TRUE(st);
  EXPECT_EQ(st->flags & fw::kStatusSensorOk, 0);
  EXPECT_NE(st->flags & fw::kStatusStorageOk, 0);
  EXPECT_GE(st->sensor_errors, 1u);
  EXPECT_EQ(link_->error_of(start_request("x", 0)), fw::ErrorCode::kSensorError);
  // A chip that comes back is found by the idle re-probe.
  module_->set_sensor_responding(true);
  loop_.run_for(2s);
  EXPECT_NE(link_->call<fw::StatusResponse>(fw::StatusRequest{})->flags & fw::kStatusSensorOk, 0);
}

TEST_F(SimulatedModuleTest, RetriedStateChangingRequestsGetTheCachedAnswer) {
  boot(config());
  const auto start = link_->encode(start_request("once", 0), 77);
  link_->send_bytes(start);
  const auto first = link_->wait_frame(77);
  link_->send_bytes(start);  // the host did not see the answer and retries
  const auto second = link_->wait_frame(77);
  ASSERT_TRUE(first && second);
  EXPECT_EQ(first->header.type, fw::MessageType::kStartRecordingResponse);
  EXPECT_EQ(first->payload, second->payload);

  fw::TimeSyncRequest sync;
  sync.host_time_ns = 123'456'789;
  sync.write_marker = true;
  const auto sync_frame = link_->encode(sync, 78);
  link_->send_bytes(sync_frame);
  const auto s1 = link_->wait_frame(78);
  loop_.run_for(50ms);
  link_->send_bytes(sync_frame);
  const auto s2 = link_->wait_frame(78);
  ASSERT_TRUE(s1 && s2);
  EXPECT_EQ(s1->payload, s2->payload);  // same stamps, no second marker
  fw::TimeSyncResponse ts;
  ASSERT_EQ(fw::decode_message(s1->view(), ts), fw::DecodeStatus::kOk);
  EXPECT_TRUE(ts.marker_written);
  EXPECT_LE(ts.module_rx_us, ts.module_tx_us);

  loop_.run_for(1s);
  const auto stop = link_->encode(fw::StopRecordingRequest{}, 79);
  link_->send_bytes(stop);
  const auto p1 = link_->wait_frame(79, 1s);
  link_->send_bytes(stop);
  const auto p2 = link_->wait_frame(79, 1s);
  ASSERT_TRUE(p1 && p2);
  EXPECT_EQ(p1->payload, p2->payload);
  fw::StopRecordingResponse sr;
  ASSERT_EQ(fw::decode_message(p1->view(), sr), fw::DecodeStatus::kOk);
  EXPECT_TRUE(sr.was_recording);
  EXPECT_EQ(link_->list().size(), 1u);

  const DecodedFile d = decode_file(pull(sr.recording));
  ASSERT_EQ(d.markers.size(), 1u);
  EXPECT_EQ(d.markers[0].value, 78u);
  EXPECT_EQ(d.markers[0].host_time_ns, 123'456'789);
  EXPECT_EQ(d.markers[0].tick, static_cast<std::uint32_t>(ts.module_rx_us));

  const auto del = link_->encode(fw::DeleteRecordingRequest{name_of("once")}, 80);
  link_->send_bytes(del);
  const auto d1 = link_->wait_frame(80);
  link_->send_bytes(del);
  const auto d2 = link_->wait_frame(80);
  ASSERT_TRUE(d1 && d2);
  EXPECT_EQ(d1->header.type, fw::MessageType::kDeleteRecordingResponse);
  EXPECT_EQ(d1->payload, d2->payload);  // not kNotFound
  EXPECT_TRUE(link_->list().empty());
}

TEST_F(SimulatedModuleTest, RequestsConflictingWithTheRunningRecordingAreRefused) {
  boot(config());
  record("done", 0.5);
  ASSERT_TRUE(link_->call<fw::StartRecordingResponse>(start_request("live", 0)));
  loop_.run_for(1s);
  fw::ReadBlockRequest rb;
  rb.name = name_of("live");
  rb.length = 4096;
  rb.block_size = 512;
  EXPECT_EQ(link_->error_of(rb), fw::ErrorCode::kRecordingInProgress);
  EXPECT_EQ(link_->error_of(fw::DeleteRecordingRequest{name_of("live")}),
            fw::ErrorCode::kRecordingInProgress);
  EXPECT_EQ(link_->error_of(fw::ConfigureRequest{}), fw::ErrorCode::kRecordingInProgress);
  EXPECT_EQ(link_->error_of(start_request("other", 0)), fw::ErrorCode::kRecordingInProgress);
  EXPECT_EQ(link_->error_of(start_request("done", 0)), fw::ErrorCode::kRecordingInProgress);
  // Start with the running name is a retry that lost its cache entry: success, same recording.
  const auto again = link_->call<fw::StartRecordingResponse>(start_request("live", 0));
  ASSERT_TRUE(again);
  EXPECT_EQ(again->name, name_of("live"));
  const auto listed = link_->find("live");
  ASSERT_TRUE(listed);
  EXPECT_EQ(listed->flags, fw::kRecordingActive);
  EXPECT_GT(listed->imu_samples, 50u);
  rb.name = name_of("nope");
  EXPECT_EQ(link_->error_of(rb), fw::ErrorCode::kNotFound);
  // Finished recordings download while another records.
  const auto done = link_->find("done");
  ASSERT_TRUE(done);
  pull(*done);
}

TEST_F(SimulatedModuleTest, ReadBlockMarksTheEndOfTheFileWithAShortBlock) {
  boot(config());
  const fw::RecordingInfo info = record("ends", 0.5);
  ASSERT_EQ(info.size_bytes % 512, 0u);
  auto blocks_of = [&](std::uint32_t offset, std::uint32_t length, std::uint16_t bs) {
    fw::ReadBlockRequest rb;
    rb.name = name_of("ends");
    rb.offset = offset;
    rb.length = length;
    rb.block_size = bs;
    const std::uint16_t id = link_->next_id();
    link_->send(rb, id);
    std::vector<std::pair<std::uint32_t, std::size_t>> got;
    while (auto f = link_->wait_frame(id, 200ms)) {
      fw::ReadBlockResponse b;
      EXPECT_EQ(fw::decode_message(f->view(), b), fw::DecodeStatus::kOk);
      EXPECT_EQ(b.file_size, info.size_bytes);
      got.emplace_back(b.offset, b.data.size());
    }
    return got;
  };
  const std::uint32_t size = info.size_bytes;
  // The last 2 blocks of 512 and a range past the end: an empty block follows the full one.
  auto g = blocks_of(size - 1024, 4096, 512);
  ASSERT_EQ(g.size(), 3u);
  EXPECT_EQ(g[2], (std::pair<std::uint32_t, std::size_t>{size, 0}));
  // Within the file: exactly the blocks asked for.
  g = blocks_of(0, 1024, 512);
  ASSERT_EQ(g.size(), 2u);
  // A short last block ends the range by itself.
  g = blocks_of(size - 700, 4096, 512);
  ASSERT_EQ(g.size(), 2u);
  EXPECT_EQ(g[1].second, 188u);
  // At or past the end: one empty block at the end.
  g = blocks_of(size + 5000, 10, 512);
  ASSERT_EQ(g.size(), 1u);
  EXPECT_EQ(g[0], (std::pair<std::uint32_t, std::size_t>{size, 0}));
}

TEST_F(SimulatedModuleTest, LiveStreamDeliversDecimatedSamplesWhileIdle) {
  boot(config());
  fw::StreamStartRequest req;
  req.decimation = 10;
  req.duration_ms = 1000;
  const std::uint16_t id = link_->next_id();
  link_->send(req, id);
  ASSERT_TRUE(link_->receive<fw::StreamStartResponse>(id));
  loop_.run_for(1500ms);
  const auto frames = link_->take_stream_frames();
  ASSERT_FALSE(frames.empty());
  std::size_t imu = 0, mag = 0;
  for (std::size_t i = 0; i < frames.size(); ++i) {
    EXPECT_EQ(frames[i].header.request_id, id);
    fw::StreamSamples s;
    ASSERT_EQ(fw::decode_message(frames[i].view(), s), fw::DecodeStatus::kOk);
    EXPECT_EQ(s.sequence, i);
    fw::rec::RecordCursor cursor(s.records);
    fw::rec::RawRecord raw;
    while (cursor.next(raw) == fw::rec::RecordCursor::Status::kRecord) {
      imu += raw.tag == static_cast<std::uint8_t>(fw::rec::RecordTag::kImu);
      mag += raw.tag == static_cast<std::uint8_t>(fw::rec::RecordTag::kMag);
    }
  }
  EXPECT_NEAR(static_cast<double>(imu), 10.0, 1.0);  // 1 s at 100 Hz / 10
  EXPECT_NEAR(static_cast<double>(mag), 40.0, 1.0);
  const auto st = link_->call<fw::StatusResponse>(fw::StatusRequest{});
  EXPECT_EQ(st->flags & fw::kStatusStreaming, 0);  // stopped by its duration
  const auto stop = link_->call<fw::StreamStopResponse>(fw::StreamStopRequest{});
  ASSERT_TRUE(stop);
  EXPECT_EQ(stop->frames_sent, 0u);
}

TEST_F(SimulatedModuleTest, NoisyLinkStillGetsEveryAnswerAndABitExactFile) {
  rig::PipeConfig p;
  p.device_to_host = rig::LineFaults{1e-3, 1e-3};
  p.host_to_device = rig::LineFaults{1e-3, 1e-3};
  p.seed = 3;
  boot(config(), p);
  fw::RecordingInfo info;
  for (int i = 0; i < 5 && info.size_bytes == 0; ++i) {
    if (link_->call<fw::StartRecordingResponse>(start_request("noisy", 5000))) break;
  }
  loop_.run_for(5500ms);
  for (int i = 0; i < 10; ++i) {
    if (auto found = link_->find("noisy")) {
      info = *found;
      break;
    }
  }
  ASSERT_GT(info.size_bytes, 0u);
  std::vector<std::uint8_t> file;
  for (int i = 0; i < 5 && crc_of(file) != info.crc32c; ++i) {
    file = link_->download("noisy", info.size_bytes, 1024);
  }
  ASSERT_EQ(crc_of(file), info.crc32c);
  const DecodedFile d = decode_file(file);
  EXPECT_TRUE(d.report.complete());
  expect_on_grid(d, 500);
  EXPECT_GT(link_->decoder_stats().crc_errors + link_->decoder_stats().cobs_errors +
                link_->decoder_stats().length_mismatches,
            0u);
}

TEST_F(SimulatedModuleTest, SameSeedGivesTheSameFile) {
  boot(config());
  const std::vector<std::uint8_t> a = pull(record("same", 2.0));
  TearDown();
  SetUp();
  boot(config());
  const std::vector<std::uint8_t> b = pull(record("same", 2.0));
  EXPECT_EQ(a, b);
}

TEST_F(SimulatedModuleTest, ClockErrorScalesTheModuleTicks) {
  SimulatedModuleConfig c = config();
  c.clock_ppm = 50.0;
  boot(c);
  const std::uint64_t t0 = module_->module_time_us();
  loop_.run_for(100s);
  const std::uint64_t t1 = module_->module_time_us();
  EXPECT_EQ(t1 - t0, 100'005'000u);  // 100 s × (1 + 50e-6)
}

}  // namespace
}  // namespace imurig::sim::test
