// Protocol version 2 on the wire (firmware-protocol/PROTOCOL.md): what a version-1 host gets,
// host sessions, the error details, the read queue, the active entry's size, Status after the
// last recording is deleted, and the two causes of lost samples counted apart. Raw frames into
// the simulated module's link, decoded frames out, on virtual time.
#include <gtest/gtest.h>

#include <filesystem>
#include <string>

#include "firmware-protocol/byte_io.hpp"
#include "rig/sim/module/simulated_module.hpp"
#include "rig/transport/memory_pipe.hpp"
#include "tests/rig/module_sim/module_test_link.hpp"

namespace imurig::sim::test {
namespace {

namespace fs = std::filesystem;

fw::RecordingName v2_name(const std::string& s) {
  fw::RecordingName n;
  n.assign(s);
  return n;
}

fw::StartRecordingRequest v2_start(const std::string& name, std::uint32_t duration_ms) {
  fw::StartRecordingRequest r;
  r.name = v2_name(name);
  r.duration_ms = duration_ms;
  return r;
}

class ProtocolV2Test : public ::testing::Test {
 protected:
  void SetUp() override {
    rig::set_time_mode(rig::TimeMode::kVirtual);
    const auto* info = ::testing::UnitTest::GetInstance()->current_test_info();
    dir_ = fs::temp_directory_path() /
           (std::string("imurig_v2_") + info->name() + "_" + std::to_string(::getpid()));
    fs::remove_all(dir_);
  }
  void TearDown() override {
    link_.reset();
    module_.reset();
    pipe_.reset();
    fs::remove_all(dir_);
  }

  void boot(SamplingContext sampling = SamplingContext::kTimerInterrupt) {
    SimulatedModuleConfig c;
    c.storage_dir = dir_;
    c.seed = 13;
    c.sampling = sampling;
    pipe_ = std::make_unique<rig::MemoryPipe>(loop_, rig::PipeConfig{});
    module_ = std::make_unique<SimulatedModule>(loop_, pipe_->device_end(), c);
    link_ = std::make_unique<ModuleTestLink>(loop_, pipe_->host_end());
    module_->start();
    ASSERT_TRUE(loop_.run_until([this] { return module_->ready(); },
                                rig::RigClock::now() + std::chrono::seconds(5)));
  }

  /// A frame with header `version` and a raw payload; the first answer with `id`.
  std::optional<RxFrame> raw_exchange(std::uint8_t version, fw::MessageType type, std::uint16_t id,
                                      std::span<const std::uint8_t> payload) {
    fw::FrameHeader h;
    h.version = version;
    h.type = type;
    h.request_id = id;
    std::vector<std::uint8_t> frame(fw::max_encoded_frame_size(payload.size()));
    frame.resize(fw::encode_frame(h, payload, {}, frame));
    link_->send_bytes(frame);
    return link_->wait_frame(id);
  }

  fw::ErrorResponse error_of(const RxFrame& f) {
    fw::ErrorResponse e;
    EXPECT_EQ(f.header.type, fw::MessageType::kErrorResponse);
    EXPECT_EQ(fw::decode_message(f.view(), e), fw::DecodeStatus::kOk);
    return e;
  }

  rig::EventLoop loop_;
  fs::path dir_;
  std::unique_ptr<rig::MemoryPipe> pipe_;
  std::unique_ptr<SimulatedModule> module_;
  std::unique_ptr<ModuleTestLink> link_;
};

TEST_F(ProtocolV2Test, AVersionOneHostGetsUnsupportedVersionAndChangesNothing) {
  boot();
  // Version 1's Identify: an empty payload, version 1 in the header.
  const std::optional<RxFrame> id = raw_exchange(1, fw::MessageType::kIdentifyRequest, 1, {});
  ASSERT_TRUE(id);
  EXPECT_EQ(id->header.version, 2);  // the module's own version
  const fw::ErrorResponse e = error_of(*id);
  EXPECT_EQ(e.code, fw::ErrorCode::kUnsupportedVersion);
  EXPECT_EQ(e.request_type, 0x01);
  EXPECT_EQ(e.supported_version, 2);
  EXPECT_EQ(e.detail, 1u);
  // A version-1 StartRecording is not executed.
  std::array<std::uint8_t, 6> start{1, 'X', 0, 0, 0, 0};
  const std::optional<RxFrame> s =
      raw_exchange(1, fw::MessageType::kStartRecordingRequest, 2, start);
  ASSERT_TRUE(s);
  EXPECT_EQ(error_of(*s).code, fw::ErrorCode::kUnsupportedVersion);
  EXPECT_TRUE(link_->list().empty());
  EXPECT_EQ(link_->call<fw::StatusResponse>(fw::StatusRequest{})->state, fw::ModuleState::kIdle);
}

TEST_F(ProtocolV2Test, IdentifyOpensASessionAndZeroOnlyAsks) {
  boot();
  fw::IdentifyRequest ask;
  EXPECT_EQ(link_->call<fw::IdentifyResponse>(ask)->session, 0u);  // none since boot
  fw::IdentifyRequest open;
  open.session = 0xCAFE'F00Du;
  EXPECT_EQ(link_->call<fw::IdentifyResponse>(open)->session, 0xCAFE'F00Du);
  EXPECT_EQ(link_->call<fw::IdentifyResponse>(ask)->session, 0xCAFE'F00Du);
  // A StartRecording cached in this session, then the same session again: still cached.
  const auto frame = link_->encode(v2_start("S", 0), 40);
  link_->send_bytes(frame);
  const auto first = link_->wait_frame(40);
  ASSERT_TRUE(link_->call<fw::IdentifyResponse>(open));
  link_->send_bytes(frame);
  const auto again = link_->wait_frame(40);
  ASSERT_TRUE(first && again);
  EXPECT_EQ(first->payload, again->payload);
  // A new session: the same bytes are a new request (the running name: success, §4.2).
  fw::IdentifyRequest other;
  other.session = 0x0BAD'CAFEu;
  ASSERT_TRUE(link_->call<fw::IdentifyResponse>(other));
  ASSERT_TRUE(link_->call<fw::StopRecordingResponse>(fw::StopRecordingRequest{}, 2s));
  link_->send_bytes(frame);
  const auto fresh = link_->wait_frame(40);
  ASSERT_TRUE(fresh);
  EXPECT_EQ(fresh->header.type, fw::MessageType::kErrorResponse);  // "S" exists finished now
  EXPECT_EQ(error_of(*fresh).code, fw::ErrorCode::kAlreadyExists);
}

TEST_F(ProtocolV2Test, ErrorDetailsAreTheDocumentedCodes) {
  boot();
  auto detail_of =
      [&](fw::MessageType type, std::uint16_t id,
          std::vector<std::uint8_t> payload) -> std::pair<fw::ErrorCode, std::uint32_t> {
    const auto f = raw_exchange(fw::kProtocolVersion, type, id, payload);
    if (!f) return {fw::ErrorCode::kNone, 0};
    const fw::ErrorResponse e = error_of(*f);
    return {e.code, e.detail};
  };
  using P = std::pair<fw::ErrorCode, std::uint32_t>;
  // Truncated, trailing bytes, a value that does not decode.
  EXPECT_EQ(detail_of(fw::MessageType::kIdentifyRequest, 1, {1, 2}),
            P(fw::ErrorCode::kBadPayload, 1));
  EXPECT_EQ(detail_of(fw::MessageType::kStatusRequest, 2, {0}), P(fw::ErrorCode::kBadPayload, 2));
  EXPECT_EQ(detail_of(fw::MessageType::kStartRecordingRequest, 3, {1, '.', 0, 0, 0, 0}),
            P(fw::ErrorCode::kInvalidArgument, 3));
  EXPECT_EQ(detail_of(fw::MessageType::kStreamStartRequest, 4, {0, 0, 0, 0, 0, 0}),
            P(fw::ErrorCode::kInvalidArgument, 3));  // decimation 0
  EXPECT_EQ(detail_of(fw::MessageType::kReadBlockRequest, 5,
                      {1, 'A', 0, 0, 0, 0, 1, 0, 0, 0, 0x01, 0x10}),  // block_size 4097
            P(fw::ErrorCode::kInvalidArgument, 3));
  EXPECT_EQ(detail_of(fw::MessageType::kReadBlockRequest, 6,
                      {1, 'A', 0, 0, 0, 0, 1, 0, 0, 0, 0x00, 0x02}),
            P(fw::ErrorCode::kNotFound, 0));
  EXPECT_EQ(detail_of(static_cast<fw::MessageType>(0x3C), 7, {}),
            P(fw::ErrorCode::kUnknownType, 0));
  // Configure: the first invalid field's number (9: imu_period_us).
  fw::SensorConfig bad;
  bad.imu_period_us = 1;
  std::vector<std::uint8_t> config(fw::kSensorConfigWireSize);
  fw::ByteWriter w(config);
  fw::write_sensor_config(w, bad);
  EXPECT_EQ(detail_of(fw::MessageType::kConfigureRequest, 8, config),
            P(fw::ErrorCode::kInvalidArgument, 9));
}

TEST_F(ProtocolV2Test, TheReadQueueHoldsFourRanges) {
  boot();
  ASSERT_TRUE(link_->call<fw::StartRecordingResponse>(v2_start("q", 3000)));
  loop_.run_for(3500ms);
  const auto info = link_->find("q");
  ASSERT_TRUE(info);
  ASSERT_GT(info->size_bytes, 4096u);
  // Eight ranges of the whole file in one write.
  std::vector<std::uint8_t> burst;
  std::vector<std::uint16_t> ids;
  for (int i = 0; i < 8; ++i) {
    fw::ReadBlockRequest rb;
    rb.name = v2_name("q");
    rb.length = info->size_bytes;
    rb.block_size = 512;
    ids.push_back(link_->next_id());
    const auto f = link_->encode(rb, ids.back());
    burst.insert(burst.end(), f.begin(), f.end());
  }
  link_->send_bytes(burst);
  int served = 0;
  int busy = 0;
  for (std::uint16_t id : ids) {
    const auto f = link_->wait_frame(id, 5s);
    ASSERT_TRUE(f);
    if (f->header.type == fw::MessageType::kReadBlockResponse) ++served;
    if (f->header.type == fw::MessageType::kErrorResponse) {
      EXPECT_EQ(error_of(*f).code, fw::ErrorCode::kBusy);
      ++busy;
    }
  }
  EXPECT_EQ(served, 4);
  EXPECT_EQ(busy, 4);
}

TEST_F(ProtocolV2Test, TheActiveEntrySizeIsTheBytesOnTheCard) {
  boot();
  ASSERT_TRUE(link_->call<fw::StartRecordingResponse>(v2_start("act", 0)));
  for (int i = 0; i < 5; ++i) {
    loop_.run_for(700ms);
    const auto st = link_->call<fw::StatusResponse>(fw::StatusRequest{});
    const auto listed = link_->find("act");
    ASSERT_TRUE(st && listed);
    EXPECT_EQ(listed->flags, fw::kRecordingActive);
    EXPECT_EQ(listed->size_bytes, st->bytes_written);  // no block written in between
    EXPECT_EQ(listed->size_bytes % 512, 0u);
  }
}

TEST_F(ProtocolV2Test, StatusNamesNoRecordingOnceTheLastOneIsDeleted) {
  boot();
  ASSERT_TRUE(link_->call<fw::StartRecordingResponse>(v2_start("first", 300)));
  loop_.run_for(700ms);
  ASSERT_TRUE(link_->call<fw::StartRecordingResponse>(v2_start("last", 300)));
  loop_.run_for(700ms);
  ASSERT_TRUE(
      link_->call<fw::DeleteRecordingResponse>(fw::DeleteRecordingRequest{v2_name("first")}));
  auto st = link_->call<fw::StatusResponse>(fw::StatusRequest{});
  ASSERT_TRUE(st);
  EXPECT_EQ(st->recording, v2_name("last"));  // another one went: unchanged
  EXPECT_GT(st->imu_samples, 0u);
  ASSERT_TRUE(
      link_->call<fw::DeleteRecordingResponse>(fw::DeleteRecordingRequest{v2_name("last")}));
  st = link_->call<fw::StatusResponse>(fw::StatusRequest{});
  ASSERT_TRUE(st);
  EXPECT_TRUE(st->recording.empty());
  EXPECT_EQ(st->imu_samples, 0u);
  EXPECT_EQ(st->bytes_written, 0u);
  EXPECT_EQ(st->elapsed_ms, 0u);
}

TEST_F(ProtocolV2Test, StorageLagCountsAsDroppedNotMissed) {
  boot();
  ASSERT_TRUE(link_->call<fw::StartRecordingResponse>(v2_start("lag", 0)));
  loop_.run_for(300ms);
  // A 6 s write: the 16 block buffers (~3.9 s of data) fill, later samples are dropped.
  module_->inject_storage_spike(6s);
  loop_.run_for(8s);
  const auto st = link_->call<fw::StatusResponse>(fw::StatusRequest{});
  ASSERT_TRUE(st);
  EXPECT_GT(st->dropped_samples, 100u);
  EXPECT_EQ(st->missed_samples, 0u);  // the interrupt kept the sampling schedule
}

TEST_F(ProtocolV2Test, ALateSamplerCountsAsMissedNotDropped) {
  boot(SamplingContext::kMainLoop);  // no timer interrupt: an SD spike delays the sampler
  ASSERT_TRUE(link_->call<fw::StartRecordingResponse>(v2_start("late", 0)));
  loop_.run_for(300ms);
  module_->inject_storage_spike(150ms);
  loop_.run_for(1s);
  const auto st = link_->call<fw::StatusResponse>(fw::StatusRequest{});
  ASSERT_TRUE(st);
  EXPECT_GT(st->missed_samples, 10u);  // 150 ms at 100 Hz, less the one taken late
  EXPECT_EQ(st->dropped_samples, 0u);
}

}  // namespace
}  // namespace imurig::sim::test
