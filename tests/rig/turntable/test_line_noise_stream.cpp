// sim::LineNoiseStream: the line noise `rig sim` puts on its pty, tested in process on virtual
// time around a MemoryPipe end (the same wrapper, a stream it does not own).
#include <gtest/gtest.h>

#include <array>
#include <memory>
#include <span>
#include <string>

#include "rig/sim/line_noise_stream.hpp"
#include "tests/rig/turntable/turntable_test_support.hpp"

namespace imurig::rig {
namespace {

using namespace std::chrono_literals;

std::span<const std::uint8_t> bytes(const std::string& s) {
  return {reinterpret_cast<const std::uint8_t*>(s.data()), s.size()};
}

TEST(LineNoiseStream, PassesBytesUntouchedWithoutFaults) {
  test::VirtualTime time;
  EventLoop loop;
  MemoryPipe pipe(loop, test::zaber_line());
  auto host = pipe.host_end();
  auto device = pipe.device_end();
  sim::LineNoiseStream noisy(*device, {}, {}, 1);
  const std::string line = "@01 1 OK IDLE -- 0\r\n";
  ASSERT_FALSE(write_all(loop, noisy, bytes(line), 1s).error);
  std::array<std::uint8_t, 64> buffer{};
  const auto r = read_some(loop, *host, buffer, 1s);
  ASSERT_FALSE(r.error);
  EXPECT_EQ(std::string(reinterpret_cast<const char*>(buffer.data()), r.bytes), line);
  EXPECT_EQ(noisy.counters().corrupted + noisy.counters().dropped, 0u);
}

TEST(LineNoiseStream, AReadWhoseBytesAreAllLostKeepsWaiting) {
  test::VirtualTime time;
  EventLoop loop;
  MemoryPipe pipe(loop, test::zaber_line());
  auto host = pipe.host_end();
  auto device = pipe.device_end();
  sim::LineNoiseStream noisy(*device, {}, LineFaults{0.0, 1.0}, 1);
  ASSERT_FALSE(write_all(loop, *host, bytes("/1 get pos\n"), 1s).error);
  std::array<std::uint8_t, 64> buffer{};
  const auto r = read_some(loop, noisy, buffer, 100ms);
  EXPECT_EQ(r.error, make_error_code(TransportErrc::kTimeout));
  EXPECT_EQ(noisy.counters().dropped, 11u);
  EXPECT_THROW(sim::LineNoiseStream(*device, LineFaults{1.5, 0.0}, {}, 1), std::invalid_argument);
}

// The driver through a stage whose own line is noisy: retries, never a wrong position.
TEST(LineNoiseStream, GarbledStageLineNeverGivesTheDriverAWrongPosition) {
  test::VirtualTime time;
  EventLoop loop;
  MemoryPipe pipe(loop, test::zaber_line());
  auto host = pipe.host_end();
  auto device = pipe.device_end();
  const LineFaults noise{0.002, 0.001};
  sim::ZaberStageSim stage(loop, std::make_unique<sim::LineNoiseStream>(*device, noise, noise, 9),
                           sim::ZaberStageConfig{});
  zaber::DriverConfig config;
  config.max_attempts = 6;
  zaber::ZaberDriver driver(loop, *host, config);
  ASSERT_TRUE(driver.identify());
  const auto start = driver.position();
  ASSERT_TRUE(start);
  ASSERT_TRUE(driver.move_revolutions(2, 180.0));
  std::size_t wrong = 0;
  WaitOptions wait;
  wait.on_sample = [&](const PositionReading& r) {
    const double truth = stage.world_microsteps(seconds_since_start(r.t_host));
    const double bound = 180.0 / zaber::kDefaultDegreesPerMicrostep *
                             std::chrono::duration<double>(r.uncertainty).count() +
                         1.0;
    if (std::abs(static_cast<double>(r.microsteps) - truth) > bound) ++wrong;
  };
  const auto end = driver.wait_until_idle(wait);
  ASSERT_TRUE(end) << end.error().message;
  EXPECT_EQ(end->microsteps, start->microsteps + 2 * 1536000);
  EXPECT_EQ(wrong, 0u);
  EXPECT_GT(driver.stats().discarded_lines + driver.stats().timeouts, 5u);  // the noise was real
}

}  // namespace
}  // namespace imurig::rig
