// SerialStream through the real serial path: a pty slave opened by path as a serial port (the
// same Asio serial_port code that drives /dev/ttyACM0), with the simulator side on the master.
// Ptys are real file descriptors, so these tests run on wall time (at least one test drives the
// real serial path over ptys: docs/development.md, "Test policy"); each takes a few milliseconds.
#include <gtest/gtest.h>

#include <termios.h>

#include <array>
#include <memory>
#include <numeric>
#include <string>
#include <vector>

#include "rig/transport/pty_pair.hpp"
#include "rig/transport/serial_stream.hpp"
#include "tests/rig/transport/transport_test_support.hpp"

namespace imurig::rig {
namespace {

using ::imurig::rig::test::read_exactly;
using ::imurig::rig::test::settings_for;
using ::imurig::rig::test::WallTime;

using namespace std::chrono_literals;

std::vector<std::uint8_t> every_byte_value() {
  std::vector<std::uint8_t> bytes(256);
  std::iota(bytes.begin(), bytes.end(), std::uint8_t{0});
  return bytes;
}

TEST(SerialStream, CarriesEveryByteValueBothWaysOverAPty) {
  const WallTime wall;
  EventLoop loop;
  PtyPair pty(loop);
  const auto port = open_serial(loop, settings_for(pty));
  // Every value, CR, LF, ^C, XON/XOFF and 0x00 included: raw mode must pass them untouched.
  const auto data = every_byte_value();
  ASSERT_FALSE(write_all(loop, *port, data, 500ms).error);
  EXPECT_EQ(read_exactly(loop, pty.master(), data.size(), 500ms), data);
  ASSERT_FALSE(write_all(loop, pty.master(), data, 500ms).error);
  EXPECT_EQ(read_exactly(loop, *port, data.size(), 500ms), data);
  EXPECT_EQ(port->describe(), "serial://" + pty.slave_path() + "?baud=115200");
}

TEST(SerialStream, ReadTimesOutAndTheStreamStaysUsable) {
  const WallTime wall;
  EventLoop loop;
  PtyPair pty(loop);
  const auto port = open_serial(loop, settings_for(pty));
  std::array<std::uint8_t, 16> buffer{};
  const auto r = read_some(loop, *port, buffer, 30ms);
  EXPECT_EQ(r.error, TransportErrc::kTimeout);
  EXPECT_EQ(r.bytes, 0u);
  EXPECT_TRUE(port->is_open());
  const std::vector<std::uint8_t> reply = {'@', '0', '1', '\r', '\n'};
  ASSERT_FALSE(write_all(loop, pty.master(), reply, 500ms).error);
  EXPECT_EQ(read_exactly(loop, *port, reply.size(), 500ms), reply);
}

TEST(SerialStream, AppliesTheLineSettingsInRawMode) {
  const WallTime wall;
  EventLoop loop;
  PtyPair pty(loop);
  SerialSettings s = settings_for(pty);
  s.baud = 9600;
  s.data_bits = 7;
  s.parity = Parity::kEven;
  s.stop_bits = StopBits::kTwo;
  s.flow = FlowControl::kHardware;
  const auto port = open_serial(loop, s);
  EXPECT_TRUE(port->is_pseudo_terminal());
  termios tio{};
  ASSERT_EQ(::tcgetattr(port->native_handle(), &tio), 0);
  EXPECT_EQ(::cfgetospeed(&tio), static_cast<speed_t>(B9600));
  EXPECT_NE(tio.c_cflag & CSTOPB, 0u);
  EXPECT_NE(tio.c_cflag & CRTSCTS, 0u);
  EXPECT_NE(tio.c_cflag & CREAD, 0u);
  EXPECT_NE(tio.c_cflag & CLOCAL, 0u);
  // A pty is always 8 bits without parity (Linux enforces it); the settings still say 7E2.
  EXPECT_EQ(tio.c_cflag & CSIZE, static_cast<tcflag_t>(CS8));
  EXPECT_EQ(tio.c_lflag & (ICANON | ECHO | ISIG | IEXTEN), 0u);
  EXPECT_EQ(tio.c_iflag & (IXON | ICRNL | INLCR | ISTRIP), 0u);
  EXPECT_EQ(tio.c_oflag & OPOST, 0u);
  EXPECT_EQ(tio.c_cc[VMIN], 1);
  EXPECT_EQ(tio.c_cc[VTIME], 0);
  EXPECT_EQ(port->settings(), s);
  EXPECT_EQ(port->describe(),
            "serial://" + pty.slave_path() + "?baud=9600&data=7&parity=even&stop=2&flow=hardware");
}

TEST(SerialStream, SoftwareFlowControlSetsXonXoff) {
  const WallTime wall;
  EventLoop loop;
  PtyPair pty(loop);
  SerialSettings s = settings_for(pty);
  s.flow = FlowControl::kSoftware;
  const auto port = open_serial(loop, s);
  termios tio{};
  ASSERT_EQ(::tcgetattr(port->native_handle(), &tio), 0);
  EXPECT_EQ(tio.c_iflag & (IXON | IXOFF), static_cast<tcflag_t>(IXON | IXOFF));
  EXPECT_EQ(tio.c_cflag & CRTSCTS, 0u);
}

TEST(SerialStream, DtrIsIgnoredOnAPtyWhichHasNoModemLines) {
  const WallTime wall;
  EventLoop loop;
  PtyPair pty(loop);
  SerialSettings s = settings_for(pty);
  s.dtr = false;
  const auto port = open_serial(loop, s);
  EXPECT_FALSE(port->has_modem_lines());
  EXPECT_FALSE(port->set_dtr(true));
  EXPECT_TRUE(port->settings().dtr);
}

TEST(SerialStream, RefusesTwelveHundredBaudBeforeOpening) {
  const WallTime wall;
  EventLoop loop;
  PtyPair pty(loop);
  SerialSettings s = settings_for(pty);
  s.baud = kDueEraseBaud;
  try {
    open_serial(loop, s);
    ADD_FAILURE() << "1200 baud accepted";
  } catch (const std::invalid_argument& e) {
    const std::string message = e.what();
    EXPECT_NE(message.find(pty.slave_path()), std::string::npos) << message;
    EXPECT_NE(message.find("1200-baud touch"), std::string::npos) << message;
    EXPECT_NE(message.find("erases"), std::string::npos) << message;
  }
}

TEST(SerialStream, OpenErrorsNameThePortAndTheReason) {
  const WallTime wall;
  EventLoop loop;
  SerialSettings missing;
  missing.path = "/dev/imurig-no-such-port";
  try {
    open_serial(loop, missing);
    ADD_FAILURE() << "opened a port that does not exist";
  } catch (const SerialPortError& e) {
    const std::string message = e.what();
    EXPECT_EQ(e.code(), std::errc::no_such_file_or_directory);
    EXPECT_NE(message.find("'/dev/imurig-no-such-port'"), std::string::npos) << message;
    EXPECT_NE(message.find("No such file or directory"), std::string::npos) << message;
    EXPECT_NE(message.find("rig ports"), std::string::npos) << message;
  }
  SerialSettings not_a_tty;
  not_a_tty.path = "/dev/null";
  try {
    open_serial(loop, not_a_tty);
    ADD_FAILURE() << "opened /dev/null as a serial port";
  } catch (const SerialPortError& e) {
    const std::string message = e.what();
    EXPECT_NE(message.find("'/dev/null'"), std::string::npos) << message;
    EXPECT_NE(message.find("not a serial device"), std::string::npos) << message;
  }
}

TEST(SerialStream, RefusesToOpenInVirtualTime) {
  set_time_mode(TimeMode::kVirtual);
  EventLoop loop;
  SerialSettings s;
  s.path = "/dev/ttyACM0";
  try {
    open_serial(loop, s);
    ADD_FAILURE() << "opened a port in virtual time";
  } catch (const std::logic_error& e) {
    const std::string message = e.what();
    EXPECT_NE(message.find("/dev/ttyACM0"), std::string::npos) << message;
    EXPECT_NE(message.find("kScaledWall"), std::string::npos) << message;
  }
  EXPECT_THROW(PtyPair{loop}, std::logic_error);
}

TEST(SerialStream, PeerHangupIsClosedOnReadAndLinkDownOnWrite) {
  const WallTime wall;
  EventLoop loop;
  auto pty = std::make_unique<PtyPair>(loop);
  const auto port = open_serial(loop, settings_for(*pty));
  pty.reset();  // the simulated device goes away
  std::array<std::uint8_t, 16> buffer{};
  EXPECT_EQ(read_some(loop, *port, buffer, 500ms).error, TransportErrc::kClosed);
  const std::vector<std::uint8_t> data = {1, 2, 3};
  EXPECT_EQ(write_all(loop, *port, data, 500ms).error, TransportErrc::kLinkDown);
}

TEST(SerialStream, CancelAbortsAndCloseCompletesPendingReadsAsClosed) {
  const WallTime wall;
  EventLoop loop;
  PtyPair pty(loop);
  const auto port = open_serial(loop, settings_for(pty));
  std::array<std::uint8_t, 16> buffer{};
  std::error_code first;
  bool done = false;
  port->async_read_some(buffer, [&](const std::error_code& ec, std::size_t) {
    first = ec;
    done = true;
  });
  port->cancel();
  ASSERT_TRUE(loop.run_until([&] { return done; }, RigClock::now() + 500ms));
  EXPECT_EQ(first, TransportErrc::kAborted);

  done = false;
  port->async_read_some(buffer, [&](const std::error_code& ec, std::size_t) {
    first = ec;
    done = true;
  });
  port->close();
  EXPECT_FALSE(port->is_open());
  ASSERT_TRUE(loop.run_until([&] { return done; }, RigClock::now() + 500ms));
  EXPECT_EQ(first, TransportErrc::kClosed);
  EXPECT_EQ(read_some(loop, *port, buffer, 100ms).error, TransportErrc::kClosed);
  const std::vector<std::uint8_t> data = {1};
  EXPECT_EQ(write_all(loop, *port, data, 100ms).error, TransportErrc::kClosed);
}

TEST(SerialStream, DestroyingTheStreamWithAReadPendingIsSafe) {
  const WallTime wall;
  EventLoop loop;
  PtyPair pty(loop);
  auto port = open_serial(loop, settings_for(pty));
  std::array<std::uint8_t, 16> buffer{};
  std::error_code result;
  bool done = false;
  port->async_read_some(buffer, [&](const std::error_code& ec, std::size_t) {
    result = ec;
    done = true;
  });
  port.reset();
  ASSERT_TRUE(loop.run_until([&] { return done; }, RigClock::now() + 500ms));
  EXPECT_EQ(result, TransportErrc::kClosed);
}

}  // namespace
}  // namespace imurig::rig
