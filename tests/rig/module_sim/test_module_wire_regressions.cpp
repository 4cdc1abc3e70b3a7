// Wire-level regressions of the simulated module (the firmware core on simulated hardware):
// frames encoded with the codec go into the module's link as raw bytes, what comes back is
// decoded frame by frame. Each test pins one defect an independent client met:
//  - deleting a finished recording while another one records,
//  - request ids reused by a new host session (a new host process starts again at id 1),
//  - input bursts (many requests in one write, noise, an oversized frame, no delimiter),
//  - a listing check value that depended only on the file's block count (PROTOCOL.md §3.10).
// Times are module (virtual) time.
#include <gtest/gtest.h>

#include <cstdio>
#include <filesystem>
#include <random>
#include <string>

#include "firmware-protocol/byte_io.hpp"
#include "firmware-protocol/cobs.hpp"
#include "firmware-protocol/crc32.hpp"
#include "firmware-protocol/crc32c.hpp"
#include "rig/sim/module/simulated_module.hpp"
#include "rig/transport/memory_pipe.hpp"
#include "tests/rig/module_sim/module_test_link.hpp"

namespace imurig::sim::test {
namespace {

namespace fs = std::filesystem;

fw::RecordingName wire_name(const std::string& s) {
  fw::RecordingName n;
  n.assign(s);
  return n;
}

fw::StartRecordingRequest wire_start(const std::string& name, std::uint32_t duration_ms) {
  fw::StartRecordingRequest r;
  r.name = wire_name(name);
  r.duration_ms = duration_ms;
  return r;
}

class WireRegressionTest : public ::testing::Test {
 protected:
  void SetUp() override {
    rig::set_time_mode(rig::TimeMode::kVirtual);
    const auto* info = ::testing::UnitTest::GetInstance()->current_test_info();
    dir_ = fs::temp_directory_path() /
           (std::string("imurig_wire_") + info->name() + "_" + std::to_string(::getpid()));
    fs::remove_all(dir_);
    SimulatedModuleConfig c;
    c.storage_dir = dir_;
    c.seed = 11;
    pipe_ = std::make_unique<rig::MemoryPipe>(loop_, rig::PipeConfig{});
    module_ = std::make_unique<SimulatedModule>(loop_, pipe_->device_end(), c);
    link_ = std::make_unique<ModuleTestLink>(loop_, pipe_->host_end());
    module_->start();
    ASSERT_TRUE(loop_.run_until([this] { return module_->ready(); },
                                rig::RigClock::now() + std::chrono::seconds(5)));
  }
  void TearDown() override {
    link_.reset();
    module_.reset();
    pipe_.reset();
    fs::remove_all(dir_);
  }

  /// Sends `msg` with request id `id` and decodes the answer as Resp (nullopt: an error or none).
  template <class Resp, class Req>
  std::optional<Resp> exchange(const Req& msg, std::uint16_t id,
                               rig::RigClock::duration timeout = 500ms) {
    link_->send(msg, id);
    return link_->receive<Resp>(id, timeout);
  }

  /// Identify with a session nonce, built from raw payload bytes (u32, little endian).
  std::optional<RxFrame> identify_session(std::uint32_t session, std::uint16_t id) {
    std::array<std::uint8_t, 4> payload{};
    fw::store_u32(payload.data(), session);
    std::vector<std::uint8_t> frame(fw::max_encoded_frame_size(payload.size()));
    frame.resize(fw::encode_frame(fw::MessageType::kIdentifyRequest, id, payload, frame));
    link_->send_bytes(frame);
    return link_->wait_frame(id);
  }

  fw::RecordingInfo record(const std::string& name, std::uint32_t ms) {
    EXPECT_TRUE(link_->call<fw::StartRecordingResponse>(wire_start(name, ms)));
    loop_.run_for(std::chrono::milliseconds(ms) + 300ms);
    return link_->find(name).value_or(fw::RecordingInfo{});
  }

  /// Module time (µs) from now, after `burst` went into the link, to the answer of a Status
  /// request sent right behind it (after one delimiter, §2.1); -1 if none within 60 s.
  double status_answer_after_ms(std::span<const std::uint8_t> burst) {
    const std::uint64_t sent_us = module_->module_time_us();
    link_->send_bytes(burst);
    const std::uint16_t id = link_->next_id();
    std::vector<std::uint8_t> request = {fw::kFrameDelimiter};
    const std::vector<std::uint8_t> status = link_->encode(fw::StatusRequest{}, id);
    request.insert(request.end(), status.begin(), status.end());
    link_->send_bytes(request);
    const std::optional<RxFrame> answer = link_->wait_frame(id, 60s);
    if (!answer || answer->header.type != fw::MessageType::kStatusResponse) return -1.0;
    return static_cast<double>(module_->module_time_us() - sent_us) / 1000.0;
  }

  rig::EventLoop loop_;
  fs::path dir_;
  std::unique_ptr<rig::MemoryPipe> pipe_;
  std::unique_ptr<SimulatedModule> module_;
  std::unique_ptr<ModuleTestLink> link_;
};

// ---- deleting a finished recording while another one records -------------------------------

TEST_F(WireRegressionTest, DeletingAFinishedRecordingLeavesTheActiveOneUndisturbed) {
  const fw::RecordingInfo old = record("old", 500);  // R0000001
  ASSERT_GT(old.size_bytes, 0u);
  ASSERT_TRUE(link_->call<fw::StartRecordingResponse>(wire_start("live", 0)));  // R0000002
  loop_.run_for(1500ms);
  const std::optional<fw::RecordingInfo> before = link_->find("live");
  ASSERT_TRUE(before);
  ASSERT_GT(before->size_bytes, 0u);

  // The entry right before the active one in the module's table goes.
  ASSERT_TRUE(
      link_->call<fw::DeleteRecordingResponse>(fw::DeleteRecordingRequest{wire_name("old")}));
  const std::vector<fw::RecordingInfo> listing = link_->list();
  ASSERT_EQ(listing.size(), 1u);
  const fw::RecordingInfo& after = listing[0];
  EXPECT_EQ(after.name, wire_name("live"));
  EXPECT_EQ(after.flags, fw::kRecordingActive);
  EXPECT_GE(after.size_bytes, before->size_bytes);
  EXPECT_GE(after.imu_samples, before->imu_samples);
  const auto status = link_->call<fw::StatusResponse>(fw::StatusRequest{});
  ASSERT_TRUE(status);
  EXPECT_EQ(status->state, fw::ModuleState::kRecording);
  EXPECT_EQ(status->recording, wire_name("live"));

  loop_.run_for(1s);
  const auto stop = link_->call<fw::StopRecordingResponse>(fw::StopRecordingRequest{}, 2s);
  ASSERT_TRUE(stop);
  ASSERT_TRUE(stop->was_recording);
  EXPECT_EQ(stop->recording.name, wire_name("live"));
  EXPECT_EQ(stop->recording.flags, 0);
  EXPECT_GT(stop->recording.imu_samples, 250u);  // 2.5 s at 100 Hz
  const std::optional<fw::RecordingInfo> closed = link_->find("live");
  ASSERT_TRUE(closed);
  EXPECT_EQ(*closed, stop->recording);

  // Its blocks download (no kBusy) and decode complete, as listed.
  const std::vector<std::uint8_t> file = link_->download("live", closed->size_bytes, 4096, 16);
  ASSERT_EQ(file.size(), closed->size_bytes);
  EXPECT_EQ(crc_of(file), closed->crc32c);
  const DecodedFile decoded = decode_file(file);
  EXPECT_TRUE(decoded.report.complete());
  EXPECT_EQ(decoded.imu_us.size(), closed->imu_samples);
  EXPECT_EQ(link_->call<fw::StatusResponse>(fw::StatusRequest{})->storage_errors, 0u);
  // Its summary is its own file's, not a stray one.
  EXPECT_TRUE(fs::exists(dir_ / "R0000002.INF"));
  EXPECT_FALSE(fs::exists(dir_ / "R0000000.INF"));

  // A deleted recording's file number is not handed out again.
  ASSERT_TRUE(
      link_->call<fw::DeleteRecordingResponse>(fw::DeleteRecordingRequest{wire_name("live")}));
  const fw::RecordingInfo next = record("next", 300);
  EXPECT_GT(next.size_bytes, 0u);
  EXPECT_TRUE(fs::exists(dir_ / "R0000003.IMR"));
  EXPECT_FALSE(fs::exists(dir_ / "R0000001.IMR"));
  EXPECT_FALSE(fs::exists(dir_ / "R0000002.IMR"));
}

// ---- the listing's file check value -----------------------------------------------------------

// The u32 right after the three counts of the first entry of a raw ListRecordingsResponse payload
// (§3.10: generation u32, total u16, first_index u16, count u8, then name, size, imu, mag, check).
std::uint32_t first_entry_check_value(const std::vector<std::uint8_t>& payload) {
  constexpr std::size_t kEntries = 4 + 2 + 2 + 1;
  const std::size_t name_length = payload.at(kEntries);
  const std::size_t check_at = kEntries + 1 + name_length + 3 * 4;
  EXPECT_GE(payload.size(), check_at + 4);
  return fw::load_u32(payload.data() + check_at);
}

TEST_F(WireRegressionTest, TwoRecordingsOfTheSameBlockCountListDifferentCheckValues) {
  const fw::RecordingInfo a = record("same_a", 2000);
  const fw::RecordingInfo b = record("same_b", 2000);
  ASSERT_GT(a.size_bytes, 2 * fw::rec::kBlockSize);
  ASSERT_EQ(a.size_bytes, b.size_bytes);  // same block count: a plain CRC-32 could not tell them

  // Bytes in: a raw ListRecordings request per entry; bytes out: the check value at its offset.
  std::vector<std::uint32_t> listed;
  for (std::uint16_t index = 0; index < 2; ++index) {
    std::array<std::uint8_t, 2> payload{};
    fw::store_u16(payload.data(), index);
    std::vector<std::uint8_t> frame(fw::max_encoded_frame_size(payload.size()));
    const std::uint16_t id = link_->next_id();
    frame.resize(fw::encode_frame(fw::MessageType::kListRecordingsRequest, id, payload, frame));
    link_->send_bytes(frame);
    const std::optional<RxFrame> answer = link_->wait_frame(id);
    ASSERT_TRUE(answer);
    ASSERT_EQ(answer->header.type, fw::MessageType::kListRecordingsResponse);
    listed.push_back(first_entry_check_value(answer->payload));
  }
  EXPECT_NE(listed[0], listed[1]);

  const std::vector<std::uint8_t> file_a = link_->download("same_a", a.size_bytes);
  const std::vector<std::uint8_t> file_b = link_->download("same_b", b.size_bytes);
  ASSERT_NE(file_a, file_b);
  EXPECT_EQ(listed[0], fw::crc32c(file_a));
  EXPECT_EQ(listed[1], fw::crc32c(file_b));
  // The residue property the old check value fell to: CRC-32 of either file is the same.
  EXPECT_EQ(fw::crc32(file_a), fw::crc32(file_b));
}

// ---- request ids across host sessions ------------------------------------------------------

TEST_F(WireRegressionTest, ANewHostSessionReusingRequestIdsGetsItsOwnAnswers) {
  // Host process 1: ids 1, 2, 3.
  ASSERT_TRUE(identify_session(0x1111'1111u, 1));
  const auto a = exchange<fw::StartRecordingResponse>(wire_start("A", 0), 2);
  ASSERT_TRUE(a);
  EXPECT_EQ(a->name, wire_name("A"));
  loop_.run_for(500ms);
  const auto stop_a = exchange<fw::StopRecordingResponse>(fw::StopRecordingRequest{}, 3, 2s);
  ASSERT_TRUE(stop_a && stop_a->was_recording);
  EXPECT_EQ(stop_a->recording.name, wire_name("A"));

  // Host process 2 starts again at id 1: the same ids, B instead of A, then a stop.
  ASSERT_TRUE(identify_session(0x2222'2222u, 1));
  const auto b = exchange<fw::StartRecordingResponse>(wire_start("B", 0), 2);
  ASSERT_TRUE(b) << "no StartRecordingResponse for B";
  EXPECT_EQ(b->name, wire_name("B"));
  EXPECT_NE(b->recording_id, a->recording_id);
  loop_.run_for(500ms);
  const std::vector<std::uint8_t> stop_frame = link_->encode(fw::StopRecordingRequest{}, 3);
  link_->send_bytes(stop_frame);
  const auto stop_b = link_->receive<fw::StopRecordingResponse>(3, 2s);
  ASSERT_TRUE(stop_b && stop_b->was_recording);
  EXPECT_EQ(stop_b->recording.name, wire_name("B"));  // its own answer, not A's
  const std::vector<std::uint8_t> stop_b_payload = link_->held()->payload;
  const std::optional<fw::RecordingInfo> listed_b = link_->find("B");
  ASSERT_TRUE(listed_b);
  EXPECT_EQ(listed_b->flags, 0);

  // Within the session a retry (same id, same payload) is still answered from the cache.
  link_->send_bytes(stop_frame);
  const std::optional<RxFrame> retried = link_->wait_frame(3, 1s);
  ASSERT_TRUE(retried);
  EXPECT_EQ(retried->payload, stop_b_payload);
}

TEST_F(WireRegressionTest, TheSameIdWithAnotherPayloadIsANewRequest) {
  // No session opened at all: the payload alone tells a retry from a new request.
  ASSERT_TRUE(exchange<fw::StartRecordingResponse>(wire_start("C", 300), 9));
  loop_.run_for(700ms);
  const auto d = exchange<fw::StartRecordingResponse>(wire_start("D", 300), 9);
  ASSERT_TRUE(d) << "the cached answer of C's start came back";
  EXPECT_EQ(d->name, wire_name("D"));
  loop_.run_for(700ms);
  EXPECT_TRUE(link_->find("C"));
  EXPECT_TRUE(link_->find("D"));
}

// ---- input bursts --------------------------------------------------------------------------

constexpr double kNormalLatencyMs = 10.0;  // a request's answer without a burst: ~0.3 ms

TEST_F(WireRegressionTest, TwentyFourRequestsInOneWriteAreAnsweredAtOnce) {
  std::vector<std::uint8_t> burst;
  std::vector<std::uint16_t> ids;
  for (int i = 0; i < 24; ++i) {
    ids.push_back(link_->next_id());
    const auto f = link_->encode(fw::StatusRequest{}, ids.back());
    burst.insert(burst.end(), f.begin(), f.end());
  }
  ASSERT_EQ(burst.size(), 288u);
  const std::uint64_t sent_us = module_->module_time_us();
  link_->send_bytes(burst);
  ASSERT_TRUE(link_->wait_frame(ids.front(), 60s));
  const double first_ms = static_cast<double>(module_->module_time_us() - sent_us) / 1000.0;
  for (std::size_t i = 1; i < ids.size(); ++i) ASSERT_TRUE(link_->wait_frame(ids[i], 60s)) << i;
  const double last_ms = static_cast<double>(module_->module_time_us() - sent_us) / 1000.0;
  std::printf("[ burst    ] 24 Status in one 288-byte write: first answer %.2f ms, all %.2f ms\n",
              first_ms, last_ms);
  EXPECT_LT(first_ms, kNormalLatencyMs);
  EXPECT_LT(last_ms, 24 * kNormalLatencyMs);
}

TEST_F(WireRegressionTest, FourKilobytesOfNoiseCostOnlyTheFramesTheyTouch) {
  std::mt19937 rng(17);
  std::vector<std::uint8_t> noise(4096);
  for (auto& b : noise) b = static_cast<std::uint8_t>(rng());
  const double ms = status_answer_after_ms(noise);
  std::printf("[ burst    ] 4096 bytes of noise: next answer after %.2f ms\n", ms);
  ASSERT_GE(ms, 0.0);
  EXPECT_LT(ms, kNormalLatencyMs);
}

TEST_F(WireRegressionTest, AnOversizedFrameIsSkippedAtLineRate) {
  // A well-formed 5000-byte-payload frame: over the 4104-byte limit and the module's buffer.
  std::vector<std::uint8_t> raw(fw::kFrameHeaderSize + 5000 + 4, 0x55);
  raw[0] = fw::kProtocolVersion;
  raw[1] = fw::to_byte(fw::MessageType::kStatusRequest);
  fw::store_u16(&raw[2], 4242);
  fw::store_u16(&raw[4], 5000);
  fw::store_u32(&raw[raw.size() - 4],
                fw::crc32(std::span<const std::uint8_t>(raw).first(raw.size() - 4)));
  std::vector<std::uint8_t> wire(fw::cobs_max_encoded_size(raw.size()) + 1);
  wire.resize(fw::cobs_encode(raw, wire));
  wire.push_back(fw::kFrameDelimiter);
  ASSERT_GT(wire.size(), 5000u);
  const double ms = status_answer_after_ms(wire);
  std::printf("[ burst    ] %zu-byte oversized frame: next answer after %.2f ms\n", wire.size(),
              ms);
  ASSERT_GE(ms, 0.0);
  EXPECT_LT(ms, kNormalLatencyMs);
  EXPECT_FALSE(link_->wait_frame(4242, 10ms));  // never answered (§2.3)
}

TEST_F(WireRegressionTest, NineKilobytesWithoutADelimiterAreDroppedAtLineRate) {
  std::mt19937 rng(23);
  std::vector<std::uint8_t> junk(9000);
  for (auto& b : junk) b = static_cast<std::uint8_t>(1 + rng() % 255);
  const double ms = status_answer_after_ms(junk);
  std::printf("[ burst    ] 9000 bytes without a delimiter: next answer after %.2f ms\n", ms);
  ASSERT_GE(ms, 0.0);
  EXPECT_LT(ms, kNormalLatencyMs);
}

}  // namespace
}  // namespace imurig::sim::test
