#include <gtest/gtest.h>

#include <array>
#include <numeric>
#include <vector>

#include "rig/transport/memory_pipe.hpp"
#include "tests/rig/transport/transport_test_support.hpp"

namespace imurig::rig {
namespace {

using ::imurig::rig::test::read_exactly;

using namespace std::chrono_literals;

std::vector<std::uint8_t> counting_bytes(std::size_t n) {
  std::vector<std::uint8_t> bytes(n);
  std::iota(bytes.begin(), bytes.end(), std::uint8_t{0});
  return bytes;
}

TEST(MemoryPipe, CarriesBytesBothWaysUnchanged) {
  set_time_mode(TimeMode::kVirtual);
  EventLoop loop;
  MemoryPipe pipe(loop, {});
  auto host = pipe.host_end();
  auto device = pipe.device_end();
  const auto data = counting_bytes(200);
  ASSERT_FALSE(write_all(loop, *host, data, 1s).error);
  EXPECT_EQ(read_exactly(loop, *device, data.size(), 1s), data);
  ASSERT_FALSE(write_all(loop, *device, data, 1s).error);
  EXPECT_EQ(read_exactly(loop, *host, data.size(), 1s), data);
  EXPECT_EQ(host->describe(), "sim:sim");
}

TEST(MemoryPipe, PacesAtTheBaudRate) {
  set_time_mode(TimeMode::kVirtual);
  EventLoop loop;
  PipeConfig config;
  config.baud = 115200;
  MemoryPipe pipe(loop, config);
  auto host = pipe.host_end();
  auto device = pipe.device_end();
  const auto data = counting_bytes(11520);  // one second of line time at 8N1
  const auto start = RigClock::now();
  ASSERT_FALSE(write_all(loop, *host, data, 5s).error);
  EXPECT_EQ(RigClock::now() - start, 1s);
  EXPECT_EQ(read_exactly(loop, *device, data.size(), 1s).size(), data.size());
}

TEST(MemoryPipe, ReadTimesOutAndTheStreamStaysUsable) {
  set_time_mode(TimeMode::kVirtual);
  EventLoop loop;
  MemoryPipe pipe(loop, {});
  auto host = pipe.host_end();
  auto device = pipe.device_end();
  std::array<std::uint8_t, 8> buffer{};
  const auto r = read_some(loop, *host, buffer, 250ms);
  EXPECT_EQ(r.error, TransportErrc::kTimeout);
  EXPECT_EQ(to_ns(RigClock::now()), 250'000'000);
  const std::array<std::uint8_t, 3> hello{1, 2, 3};
  ASSERT_FALSE(write_all(loop, *device, hello, 1s).error);
  EXPECT_EQ(read_exactly(loop, *host, 3, 1s), std::vector<std::uint8_t>({1, 2, 3}));
}

TEST(MemoryPipe, InjectsSeededCorruptionAndDropsReproducibly) {
  auto run = [] {
    set_time_mode(TimeMode::kVirtual);
    EventLoop loop;
    PipeConfig config;
    config.host_to_device.corrupt_rate = 0.01;
    config.host_to_device.drop_rate = 0.01;
    config.seed = 7;
    MemoryPipe pipe(loop, config);
    auto host = pipe.host_end();
    auto device = pipe.device_end();
    const auto data = counting_bytes(10000);
    EXPECT_FALSE(write_all(loop, *host, data, 1s).error);
    std::vector<std::uint8_t> got;
    std::array<std::uint8_t, 4096> buffer{};
    for (;;) {
      const auto r = read_some(loop, *device, buffer, 10ms);
      if (r.error) break;
      got.insert(got.end(), buffer.begin(), buffer.begin() + static_cast<std::ptrdiff_t>(r.bytes));
    }
    return got;
  };
  const auto first = run();
  EXPECT_EQ(first, run());
  EXPECT_GT(first.size(), 9800u);
  EXPECT_LT(first.size(), 10000u);
}

TEST(MemoryPipe, SilentLinkLossDropsBytesUntilRestored) {
  set_time_mode(TimeMode::kVirtual);
  EventLoop loop;
  MemoryPipe pipe(loop, {});
  auto host = pipe.host_end();
  auto device = pipe.device_end();
  pipe.lose_link(2s);
  const std::array<std::uint8_t, 3> lost{9, 9, 9};
  ASSERT_FALSE(write_all(loop, *host, lost, 1s).error);
  std::array<std::uint8_t, 8> buffer{};
  EXPECT_EQ(read_some(loop, *device, buffer, 3s).error, TransportErrc::kTimeout);
  EXPECT_TRUE(pipe.link_up());
  const std::array<std::uint8_t, 2> kept{4, 5};
  ASSERT_FALSE(write_all(loop, *host, kept, 1s).error);
  EXPECT_EQ(read_exactly(loop, *device, 2, 1s), std::vector<std::uint8_t>({4, 5}));
}

TEST(MemoryPipe, DisconnectFailsOperationsWithLinkDown) {
  set_time_mode(TimeMode::kVirtual);
  EventLoop loop;
  MemoryPipe pipe(loop, {});
  auto host = pipe.host_end();
  pipe.lose_link(1s, LinkLossKind::kDisconnect);
  std::array<std::uint8_t, 8> buffer{};
  EXPECT_EQ(read_some(loop, *host, buffer, 100ms).error, TransportErrc::kLinkDown);
  loop.run_for(2s);
  EXPECT_TRUE(pipe.link_up());
}

}  // namespace
}  // namespace imurig::rig
