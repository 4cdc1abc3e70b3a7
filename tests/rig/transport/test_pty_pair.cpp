// PtyPair: a device path backed by a ByteStream, the way `rig sim` presents simulated devices.
// Wall time (real file descriptors); every test takes milliseconds.
#include <gtest/gtest.h>

#include <fcntl.h>
#include <unistd.h>

#include <array>
#include <filesystem>
#include <memory>
#include <string>
#include <vector>

#include "rig/transport/pty_pair.hpp"
#include "rig/transport/serial_stream.hpp"
#include "tests/rig/transport/transport_test_support.hpp"

namespace imurig::rig {
namespace {

using ::imurig::rig::test::settings_for;
using ::imurig::rig::test::WallTime;

using namespace std::chrono_literals;

TEST(PtyPair, SlaveIsADevicePathAndMasterAStream) {
  const WallTime wall;
  EventLoop loop;
  PtyPair pty(loop);
  EXPECT_EQ(pty.slave_path().rfind("/dev/pts/", 0), 0u) << pty.slave_path();
  EXPECT_TRUE(std::filesystem::exists(pty.slave_path()));
  EXPECT_TRUE(pty.holds_slave());
  EXPECT_TRUE(pty.master().is_open());
  EXPECT_EQ(pty.master().describe(), "pty:" + pty.slave_path() + " (master)");
  // Two pairs are two devices.
  PtyPair other(loop);
  EXPECT_NE(other.slave_path(), pty.slave_path());
}

TEST(PtyPair, DataWrittenBeforeTheClientOpensWaitsForIt) {
  const WallTime wall;
  EventLoop loop;
  PtyPair pty(loop);
  // The held slave keeps the master alive: a simulator may talk before anyone listens (a Zaber
  // stage's power-up info line) and must not see EIO meanwhile.
  const std::vector<std::uint8_t> hello = {'#', '0', '1', '\r', '\n'};
  ASSERT_FALSE(write_all(loop, pty.master(), hello, 500ms).error);
  const auto port = open_serial(loop, settings_for(pty));
  std::array<std::uint8_t, 16> buffer{};
  const auto r = read_some(loop, *port, buffer, 500ms);
  ASSERT_FALSE(r.error) << r.error.message();
  EXPECT_EQ(std::vector<std::uint8_t>(buffer.begin(), buffer.begin() + 5), hello);
}

TEST(PtyPair, MasterSeesNoErrorWhileAClientReconnects) {
  const WallTime wall;
  EventLoop loop;
  PtyPair pty(loop);
  std::array<std::uint8_t, 16> buffer{};
  for (int round = 0; round < 2; ++round) {
    const auto port = open_serial(loop, settings_for(pty));
    const std::vector<std::uint8_t> ping = {'/', static_cast<std::uint8_t>('0' + round), '\n'};
    ASSERT_FALSE(write_all(loop, *port, ping, 500ms).error);
    const auto r = read_some(loop, pty.master(), buffer, 500ms);
    ASSERT_FALSE(r.error) << r.error.message();
    EXPECT_EQ(r.bytes, ping.size());
  }
  // No client now: the master just waits.
  EXPECT_EQ(read_some(loop, pty.master(), buffer, 20ms).error, TransportErrc::kTimeout);
}

TEST(PtyPair, AfterReleaseTheMasterSeesTheClientLeave) {
  const WallTime wall;
  EventLoop loop;
  PtyPair pty(loop);
  auto port = open_serial(loop, settings_for(pty));
  pty.release_slave();
  EXPECT_FALSE(pty.holds_slave());
  pty.release_slave();  // idempotent
  port.reset();
  std::array<std::uint8_t, 16> buffer{};
  EXPECT_EQ(read_some(loop, pty.master(), buffer, 500ms).error, TransportErrc::kLinkDown);
}

TEST(PtyPair, DescriptorsAreCloseOnExec) {
  const WallTime wall;
  EventLoop loop;
  PtyPair pty(loop);
  // Helper processes (gnuplot, a `rig sim` child) must not keep the device alive.
  int cloexec_fds = 0;
  for (const auto& entry : std::filesystem::directory_iterator("/proc/self/fd")) {
    std::error_code ec;
    const auto target = std::filesystem::read_symlink(entry.path(), ec);
    if (ec) continue;
    if (target.string() != pty.slave_path() && target.string() != "/dev/ptmx" &&
        target.string() != "/dev/pts/ptmx") {
      continue;
    }
    const int fd = std::stoi(entry.path().filename().string());
    EXPECT_NE(::fcntl(fd, F_GETFD) & FD_CLOEXEC, 0) << target;
    ++cloexec_fds;
  }
  EXPECT_GE(cloexec_fds, 2);  // master and held slave
}

}  // namespace
}  // namespace imurig::rig
