#include <gtest/gtest.h>

#include <algorithm>
#include <deque>
#include <fstream>

#include <fmt/format.h>

#include "firmware-protocol/crc32.hpp"
#include "firmware-protocol/crc32c.hpp"
#include "firmware-protocol/message_codec.hpp"
#include "firmware-protocol/recording_format.hpp"
#include "rig/devices/module/download.hpp"
#include "tests/rig/module/module_test_rig.hpp"

namespace imurig::rig::module {
namespace {

using testing::ModuleTestRig;

TEST(ModuleClient, IdentifiesAndConfiguresTheSimulatedModule) {
  ModuleTestRig rig("client_identify");
  auto id = rig.client->identify();
  ASSERT_TRUE(id) << id.error().message;
  EXPECT_EQ(id.value().protocol_version, fw::kProtocolVersion);
  EXPECT_EQ(id.value().sensor.chip_id, 0xA0);
  EXPECT_GT(id.value().storage_free_bytes, 0u);

  fw::SensorConfig config;  // the paper's Table 1
  auto applied = rig.client->configure(config);
  ASSERT_TRUE(applied) << applied.error().message;
  EXPECT_EQ(applied.value(), config);
  auto read = rig.client->read_config();
  ASSERT_TRUE(read);
  EXPECT_EQ(read.value(), config);
}

TEST(ModuleClient, TwoHostProcessesBothStartingAtIdOneGetTheirOwnAnswers) {
  // `rig module record A`, `rig module stop`, then another process's `record B` and `stop`:
  // each process is a client of its own, numbering its requests from 1.
  ModuleTestRig rig("client_two_processes");
  {
    ModuleClient first(*rig.loop, *rig.host);
    auto a = first.start_recording("A");
    ASSERT_TRUE(a) << a.error().message;
    rig.loop->run_for(std::chrono::milliseconds(500));
    auto stop = first.stop_recording();
    ASSERT_TRUE(stop) << stop.error().message;
    ASSERT_TRUE(stop.value().was_recording);
  }
  ModuleClient second(*rig.loop, *rig.host);
  auto b = second.start_recording("B");
  ASSERT_TRUE(b) << b.error().message;
  EXPECT_EQ(b.value().name.view(), "B");
  rig.loop->run_for(std::chrono::milliseconds(500));
  auto stop = second.stop_recording();
  ASSERT_TRUE(stop) << stop.error().message;
  ASSERT_TRUE(stop.value().was_recording);
  EXPECT_EQ(stop.value().recording.name.view(), "B");  // its own stop, not A's cached one
  auto status = second.status();
  ASSERT_TRUE(status);
  EXPECT_EQ(status.value().state, fw::ModuleState::kIdle);
  auto list = second.list_recordings();
  ASSERT_TRUE(list);
  ASSERT_EQ(list.value().size(), 2u);
}

TEST(ModuleClient, ClockFitRecoversOffsetAndRate) {
  sim::SimulatedModuleConfig config;
  config.clock_ppm = 50.0;
  config.start_tick = 123'456;
  ModuleTestRig rig("client_clock", {}, config);
  std::vector<TimeSyncExchange> exchanges;
  for (int i = 0; i < 20; ++i) {
    auto e = rig.client->time_sync(false);
    ASSERT_TRUE(e) << e.error().message;
    exchanges.push_back(e.value());
    rig.loop->run_for(std::chrono::seconds(10));
  }
  const ClockFit fit = fit_clock(exchanges);
  EXPECT_NEAR((fit.rate - 1.0) * 1e6, 50.0, 1.0);
  EXPECT_LT(fit.residual_rms_us, 200.0);
}

TEST(ModuleClient, RecordsListsAndDownloadsBitExact) {
  ModuleTestRig rig("client_download");
  rig.record("run1", 20.0);
  const auto info = rig.info("run1");
  EXPECT_GT(info.imu_samples, 1900u);
  DownloadState state;
  auto report = fetch_recording(*rig.client, info, state);
  ASSERT_TRUE(report) << report.error().message;
  EXPECT_EQ(state.data, testing::read_bytes(rig.module_file("run1")));
  EXPECT_EQ(fw::crc32c(state.data), info.crc32c);
}

TEST(ModuleClient, RefusesToDownloadTheRecordingBeingWritten) {
  ModuleTestRig rig("client_active");
  ASSERT_TRUE(rig.client->start_recording("live", 0));
  rig.loop->run_for(std::chrono::seconds(2));
  auto list = rig.client->list_recordings();
  ASSERT_TRUE(list);
  ASSERT_EQ(list.value().size(), 1u);
  DownloadState state;
  auto report = fetch_recording(*rig.client, list.value()[0], state);
  ASSERT_FALSE(report);
  EXPECT_EQ(report.error().module_code, fw::ErrorCode::kRecordingInProgress);
  EXPECT_NE(report.error().message.find("live"), std::string::npos);
  // Asked anyway, the module refuses it too.
  fw::RecordingInfo forged = list.value()[0];
  forged.flags = 0;
  auto forced = fetch_recording(*rig.client, forged, state);
  ASSERT_FALSE(forced);
  EXPECT_EQ(forced.error().module_code, fw::ErrorCode::kRecordingInProgress);
}

TEST(ModuleClient, TenMinuteDownloadSurvivesCorruptionAndDrops) {
  ModuleTestRig rig("client_noisy");
  rig.record("long", 600.0);
  const auto info = rig.info("long");
  LineFaults faults;
  faults.corrupt_rate = 1e-3;
  faults.drop_rate = 1e-3;
  rig.pipe->set_faults(faults, faults);
  DownloadState state;
  auto report = fetch_recording(*rig.client, info, state);
  ASSERT_TRUE(report) << report.error().message;
  EXPECT_EQ(state.data, testing::read_bytes(rig.module_file("long")));
  const std::uint64_t blocks =
      (info.size_bytes + report.value().final_block_size - 1) / report.value().final_block_size;
  EXPECT_LE(report.value().requests, 5 * blocks);
  EXPECT_LT(report.value().final_block_size, 4096);  // it adapted to the noisy line
}

TEST(ModuleClient, DownloadContinuesAcrossALinkLoss) {
  ModuleTestRig rig("client_linkloss");
  rig.record("cut", 300.0);
  const auto info = rig.info("cut");
  bool cut = false;
  DownloadOptions options;
  options.progress = [&](const DownloadProgress& p) {
    if (!cut && p.bytes_received > p.total_bytes / 2) {
      cut = true;
      rig.pipe->lose_link(std::chrono::seconds(2));
    }
  };
  DownloadState state;
  auto report = fetch_recording(*rig.client, info, state, options);
  ASSERT_TRUE(cut);
  ASSERT_TRUE(report) << report.error().message;
  EXPECT_EQ(state.data, testing::read_bytes(rig.module_file("cut")));
}

TEST(ModuleClient, ResumedDownloadFetchesOnlyTheMissingBlocks) {
  ModuleTestRig rig("client_resume");
  rig.record("part", 120.0);
  const auto info = rig.info("part");
  DownloadOptions options;
  options.block_size = 1024;
  options.max_idle_rounds = 1;
  bool cut = false;
  options.progress = [&](const DownloadProgress& p) {
    if (!cut && p.bytes_received > p.total_bytes / 3) {
      cut = true;
      rig.pipe->lose_link(std::chrono::seconds(30), LinkLossKind::kDisconnect);
    }
  };
  const auto out = rig.storage / "part.bin";
  auto first = download_recording(*rig.client, "part", out, options);
  ASSERT_TRUE(cut);
  ASSERT_FALSE(first);
  EXPECT_FALSE(std::filesystem::exists(out));  // nothing that looks complete
  EXPECT_TRUE(std::filesystem::exists(out.string() + ".part"));
  DownloadState saved;
  ASSERT_TRUE(load_partial(out, info, saved));
  const std::uint64_t had = saved.bytes_present();
  EXPECT_GT(had, info.size_bytes / 3);

  rig.loop->run_for(std::chrono::seconds(31));
  options.progress = nullptr;
  options.max_idle_rounds = 10;
  auto second = download_recording(*rig.client, "part", out, options);
  ASSERT_TRUE(second) << second.error().message;
  EXPECT_EQ(second.value().bytes_resumed, had);
  // Only the holes were requested: fewer blocks than the whole file.
  const std::uint64_t missing_blocks = (info.size_bytes - had + 1023) / 1024;
  EXPECT_LE(second.value().blocks, missing_blocks + 2);
  EXPECT_EQ(testing::read_bytes(out), testing::read_bytes(rig.module_file("part")));
  EXPECT_FALSE(std::filesystem::exists(out.string() + ".part"));
}

TEST(ModuleClient, AFileAssembledFromBlocksOfTwoRecordingsIsRefused) {
  // Block 2 of recording B lands in recording A's card file (a stale or misplaced sector): every
  // block is still valid on its own, and a CRC-32 of the file is unchanged (PROTOCOL.md §3.10).
  ModuleTestRig rig("client_spliced");
  rig.record("A", 3.0);
  rig.record("B", 3.0);
  const auto info = rig.info("A");
  const auto path_a = rig.module_file("A");
  std::vector<std::uint8_t> a = testing::read_bytes(path_a);
  const std::vector<std::uint8_t> b = testing::read_bytes(rig.module_file("B"));
  constexpr std::size_t kBlock = fw::rec::kBlockSize;
  ASSERT_GE(a.size(), 3 * kBlock);
  ASSERT_GE(b.size(), 3 * kBlock);
  const std::uint32_t crc32_before = fw::crc32(a);
  std::copy_n(b.begin() + 2 * kBlock, kBlock, a.begin() + 2 * kBlock);
  ASSERT_EQ(fw::crc32(a), crc32_before);  // what the old check compared
  {
    std::ofstream f(path_a, std::ios::binary | std::ios::trunc);
    f.write(reinterpret_cast<const char*>(a.data()), static_cast<std::streamsize>(a.size()));
  }

  const auto out = rig.storage / "A.bin";
  auto pulled = download_recording(*rig.client, "A", out);
  ASSERT_FALSE(pulled);
  EXPECT_EQ(pulled.error().kind, ClientError::Kind::kVerification);
  const std::string& message = pulled.error().message;
  EXPECT_NE(message.find("recording 'A'"), std::string::npos) << message;
  EXPECT_NE(message.find(fmt::format("{:08x}", info.crc32c)), std::string::npos) << message;
  EXPECT_NE(message.find(fmt::format("{:08x}", fw::crc32c(a))), std::string::npos) << message;
  EXPECT_NE(message.find(out.string() + " not written"), std::string::npos) << message;
  EXPECT_FALSE(std::filesystem::exists(out));
  EXPECT_FALSE(std::filesystem::exists(out.string() + ".part"));  // nothing to resume from

  // fetch_recording alone refuses the same bytes and forgets them.
  DownloadState state;
  auto fetched = fetch_recording(*rig.client, info, state);
  ASSERT_FALSE(fetched);
  EXPECT_EQ(fetched.error().kind, ClientError::Kind::kVerification);
  EXPECT_EQ(state.bytes_present(), 0u);
}

TEST(ModuleClient, AnAnswerThatDoesNotAnswerWhatWasAskedIsAProtocolError) {
  set_time_mode(TimeMode::kVirtual);
  EventLoop loop;
  MemoryPipe pipe(loop, {});
  auto host = pipe.host_end();
  auto device = pipe.device_end();
  ClientOptions options;
  options.session = 0x1234'5678u;
  ModuleClient client(loop, *host, options);
  // A peer that opens the session and then answers every StartRecording with recording "A"
  // (e.g. the cached answer of another host's request).
  std::array<std::uint8_t, 256> in{};
  fw::StaticFrameDecoder<> decoder;
  std::deque<std::vector<std::uint8_t>> out;  // frames stay put while being written
  std::function<void()> serve = [&] {
    device->async_read_some(in, [&](const std::error_code& ec, std::size_t n) {
      if (ec) return;
      std::span<const std::uint8_t> bytes(in.data(), n);
      while (!bytes.empty()) {
        const auto r = decoder->feed(bytes);
        bytes = bytes.subspan(r.consumed);
        if (r.status != fw::FrameStatus::kFrame) continue;
        const fw::FrameHeader h = decoder->frame().header;
        std::vector<std::uint8_t> frame(fw::kMaxEncodedFrameSize);
        if (h.type == fw::MessageType::kIdentifyRequest) {
          fw::IdentifyResponse id;
          id.session = options.session;
          frame.resize(fw::encode_message(id, h.request_id, frame));
        } else {
          fw::StartRecordingResponse start;
          start.name.assign("A");
          frame.resize(fw::encode_message(start, h.request_id, frame));
        }
        out.push_back(std::move(frame));
        device->async_write(out.back(), [](auto, auto) {});
      }
      serve();
    });
  };
  serve();
  auto started = client.start_recording("B");
  ASSERT_FALSE(started);
  EXPECT_EQ(started.error().kind, ClientError::Kind::kProtocol);
  EXPECT_NE(started.error().message.find("'A'"), std::string::npos) << started.error().message;
  EXPECT_NE(started.error().message.find("asked 'B'"), std::string::npos)
      << started.error().message;
}

TEST(ModuleClient, NewerProtocolVersionGivesAClearError) {
  set_time_mode(TimeMode::kVirtual);
  EventLoop loop;
  MemoryPipe pipe(loop, {});
  auto host = pipe.host_end();
  auto device = pipe.device_end();
  ModuleClient client(loop, *host);
  // A peer that answers everything with a version-3 identify response.
  std::array<std::uint8_t, 256> in{};
  std::function<void()> serve = [&] {
    device->async_read_some(in, [&](const std::error_code& ec, std::size_t) {
      if (ec) return;
      fw::FrameHeader header;
      header.version = 3;
      header.type = fw::MessageType::kIdentifyResponse;
      header.request_id = 1;
      std::array<std::uint8_t, 64> payload{};
      static std::array<std::uint8_t, 128> out{};
      const std::size_t n = fw::encode_frame(header, payload, {}, out);
      device->async_write(std::span(out).first(n), [](auto, auto) {});
      serve();
    });
  };
  serve();
  auto id = client.identify();
  ASSERT_FALSE(id);
  EXPECT_EQ(id.error().kind, ClientError::Kind::kProtocol);
  EXPECT_NE(id.error().message.find("version 3"), std::string::npos) << id.error().message;
}

}  // namespace
}  // namespace imurig::rig::module

namespace imurig::rig::module {
namespace {

TEST(ModuleClient, DownloadOverA115200BaudLineRunsNearTheLineRate) {
  PipeConfig paced;
  paced.baud = 115200.0;
  testing::ModuleTestRig rig("client_paced", paced);
  rig.record("slow", 60.0);
  const auto info = rig.info("slow");
  auto id = rig.client->identify();
  ASSERT_TRUE(id) << id.error().message;
  DownloadState state;
  auto report = fetch_recording(*rig.client, info, state);
  ASSERT_TRUE(report) << report.error().message;
  EXPECT_EQ(fw::crc32c(state.data), info.crc32c);
  // 8N1: 10 bits a byte. Within 5 % of the line-rate limit of the file's bytes alone.
  const double limit_s = static_cast<double>(info.size_bytes) * 10.0 / 115200.0;
  EXPECT_LE(report.value().seconds, 1.05 * limit_s) << "limit " << limit_s << " s";
}

}  // namespace
}  // namespace imurig::rig::module
