#include "rig/transport/serial_stream.hpp"

#include <fcntl.h>
#include <sys/ioctl.h>
#include <sys/stat.h>
#include <sys/sysmacros.h>
#include <termios.h>

#include <cerrno>

#include <boost/asio/error.hpp>

#include "rig/transport/connection_string.hpp"

namespace imurig::rig {
namespace detail {

std::error_code to_transport_error(const boost::system::error_code& ec, bool closed_locally) {
  if (!ec) return {};
  namespace error = boost::asio::error;
  if (ec == error::operation_aborted) {
    return make_error_code(closed_locally ? TransportErrc::kClosed : TransportErrc::kAborted);
  }
  if (ec == error::eof || ec == error::bad_descriptor)
    return make_error_code(TransportErrc::kClosed);
  if (ec.category() == boost::system::system_category() ||
      ec.category() == boost::system::generic_category()) {
    switch (ec.value()) {
      case EIO:     // a hung-up tty: USB device unplugged, pty master gone
      case ENXIO:   // no such device (removed between open and I/O)
      case ENODEV:  // device removed
        return make_error_code(TransportErrc::kLinkDown);
      default:
        return {ec.value(), std::system_category()};
    }
  }
  return {ec.value(), std::generic_category()};
}

}  // namespace detail

namespace {

constexpr const char* kNeedsWallTime =
    "real file descriptors deliver bytes in wall time, but the rig clock is in virtual time; call "
    "set_time_mode(TimeMode::kScaledWall, scale) before opening ports";

std::string hint(const std::error_code& code) {
  if (code == std::errc::no_such_file_or_directory) {
    return " (no such device: `rig ports` lists the serial ports present)";
  }
  if (code == std::errc::permission_denied) {
    return " (add the user to the group owning the device, usually 'dialout', and log in again)";
  }
  if (code == std::errc::device_or_resource_busy) {
    return " (another program has it open; on Linux ModemManager probes new ttyACM devices, "
           "see docs/transport.md)";
  }
  if (code == std::errc::inappropriate_io_control_operation) return " (not a serial device)";
  return {};
}

[[noreturn]] void fail(const std::string& path, const std::string& step, std::error_code code) {
  throw SerialPortError(code, step + " serial port '" + path + "': " + code.message() + hint(code));
}

[[noreturn]] void fail(const std::string& path, const std::string& step,
                       const boost::system::error_code& ec) {
  fail(path, step, std::error_code(ec.value(), std::system_category()));
}

std::error_code last_os_error() {
  return {errno, std::system_category()};
}

// Unix98 pty slaves (/dev/pts/N) have character-device majors 136–143 (Linux devices.txt).
bool is_pty_slave(int fd) {
  struct stat st {};
  if (::fstat(fd, &st) != 0 || !S_ISCHR(st.st_mode)) return false;
  const unsigned m = major(st.st_rdev);
  return m >= 136 && m <= 143;
}

}  // namespace

SerialStream::SerialStream(EventLoop& loop, SerialSettings settings)
    : AsioStream(loop, to_connection_string(settings)), settings_(std::move(settings)) {
  validate(settings_);
  // In virtual time the loop jumps to a read's deadline as soon as no handler is ready, long
  // before the kernel delivers the bytes: every read would time out at once.
  if (time_mode() == TimeMode::kVirtual) {
    throw std::logic_error("serial port '" + settings_.path + "': " + kNeedsWallTime);
  }
  boost::system::error_code ec;
  io().open(settings_.path, ec);
  if (ec) fail(settings_.path, "cannot open", ec);
  configure();
}

void SerialStream::configure() {
  const int fd = native_handle();
  const std::string& path = settings_.path;
  // Asio's open applies cfmakeraw already; doing it here too makes raw mode independent of how
  // Asio was built, and sets VMIN/VTIME, which Asio leaves alone: with VMIN = 0 a non-blocking
  // read of an empty queue returns 0, which Asio reports as end-of-file.
  termios tio{};
  if (::tcgetattr(fd, &tio) != 0) fail(path, "cannot configure", last_os_error());
  ::cfmakeraw(&tio);
  tio.c_cflag |= CREAD | CLOCAL;  // receiver on; ignore carrier detect
  tio.c_cc[VMIN] = 1;
  tio.c_cc[VTIME] = 0;
  if (::tcsetattr(fd, TCSANOW, &tio) != 0) fail(path, "cannot configure", last_os_error());
  // Close-on-exec: `rig` starts helper processes (gnuplot, rig sim) that must not hold the port.
  const int fd_flags = ::fcntl(fd, F_GETFD);
  if (fd_flags >= 0) ::fcntl(fd, F_SETFD, fd_flags | FD_CLOEXEC);
  // Exclusive use; best effort (root bypasses it, some drivers lack it).
  ::ioctl(fd, TIOCEXCL);

  using boost::asio::serial_port_base;
  boost::system::error_code ec;
  io().set_option(serial_port_base::baud_rate(settings_.baud), ec);
  if (ec) fail(path, "cannot set " + std::to_string(settings_.baud) + " baud on", ec);
  // A pty has no line: it always carries 8-bit bytes without parity. Linux forces CS8 and clears
  // PARENB on a pty (and refuses CS6/CS7 with EINVAL), so these two are not applied there.
  pseudo_terminal_ = is_pty_slave(fd);
  if (!pseudo_terminal_) {
    io().set_option(serial_port_base::character_size(settings_.data_bits), ec);
    if (ec) fail(path, "cannot set " + std::to_string(settings_.data_bits) + " data bits on", ec);
    const auto parity = settings_.parity == Parity::kOdd    ? serial_port_base::parity::odd
                        : settings_.parity == Parity::kEven ? serial_port_base::parity::even
                                                            : serial_port_base::parity::none;
    io().set_option(serial_port_base::parity(parity), ec);
    if (ec) fail(path, "cannot set parity on", ec);
  }
  const auto stop = settings_.stop_bits == StopBits::kTwo ? serial_port_base::stop_bits::two
                                                          : serial_port_base::stop_bits::one;
  io().set_option(serial_port_base::stop_bits(stop), ec);
  if (ec) fail(path, "cannot set stop bits on", ec);
  const auto flow =
      settings_.flow == FlowControl::kHardware   ? serial_port_base::flow_control::hardware
      : settings_.flow == FlowControl::kSoftware ? serial_port_base::flow_control::software
                                                 : serial_port_base::flow_control::none;
  io().set_option(serial_port_base::flow_control(flow), ec);
  if (ec) fail(path, "cannot set flow control on", ec);

  if (const std::error_code dtr = set_dtr(settings_.dtr)) fail(path, "cannot set DTR on", dtr);
}

std::error_code SerialStream::set_dtr(bool on) {
  settings_.dtr = on;
  if (!modem_lines_) return {};
  int bits = TIOCM_DTR;
  if (::ioctl(native_handle(), on ? TIOCMBIS : TIOCMBIC, &bits) == 0) return {};
  const std::error_code error = last_os_error();
  // A pty has no modem control lines: the ioctl is not implemented (ENOTTY; EINVAL on some
  // kernels). Remember it so later calls are no-ops.
  if (error == std::errc::inappropriate_io_control_operation ||
      error == std::errc::invalid_argument) {
    modem_lines_ = false;
    return {};
  }
  return error;
}

std::unique_ptr<SerialStream> open_serial(EventLoop& loop, const SerialSettings& settings) {
  return std::make_unique<SerialStream>(loop, settings);
}

}  // namespace imurig::rig
