#include "rig/transport/pty_pair.hpp"

#include <fcntl.h>
#include <stdlib.h>  // posix_openpt, grantpt, unlockpt, ptsname_r
#include <termios.h>
#include <unistd.h>

#include <array>
#include <cerrno>
#include <stdexcept>
#include <system_error>

#include <boost/asio/posix/stream_descriptor.hpp>

#include "rig/transport/serial_stream.hpp"

namespace imurig::rig {
namespace {

[[noreturn]] void fail(const std::string& step) {
  throw std::system_error(errno, std::system_category(), "pseudo-terminal: " + step);
}

void set_cloexec(int fd) {
  const int flags = ::fcntl(fd, F_GETFD);
  if (flags >= 0) ::fcntl(fd, F_SETFD, flags | FD_CLOEXEC);
}

// Owns a descriptor until it is handed on.
struct Fd {
  int fd = -1;
  ~Fd() {
    if (fd >= 0) ::close(fd);
  }
  int release() {
    const int f = fd;
    fd = -1;
    return f;
  }
};

class PtyMaster final : public detail::AsioStream<boost::asio::posix::stream_descriptor> {
 public:
  PtyMaster(EventLoop& loop, int fd, const std::string& slave_path)
      : AsioStream(loop, "pty:" + slave_path + " (master)") {
    boost::system::error_code ec;
    io().assign(fd, ec);
    if (ec) {
      ::close(fd);
      throw std::system_error(ec.value(), std::system_category(),
                              "pseudo-terminal: cannot use master of " + slave_path);
    }
  }
};

}  // namespace

PtyPair::PtyPair(EventLoop& loop) {
  if (time_mode() == TimeMode::kVirtual) {
    throw std::logic_error(
        "pseudo-terminal: the rig clock is in virtual time, but a pty delivers bytes in wall "
        "time; call set_time_mode(TimeMode::kScaledWall, scale) first");
  }
  Fd master;
  master.fd = ::posix_openpt(O_RDWR | O_NOCTTY);
  if (master.fd < 0) fail("posix_openpt");
  set_cloexec(master.fd);
  if (::grantpt(master.fd) != 0) fail("grantpt");
  if (::unlockpt(master.fd) != 0) fail("unlockpt");
  std::array<char, 128> name{};
  if (::ptsname_r(master.fd, name.data(), name.size()) != 0) fail("ptsname");
  slave_path_ = name.data();

  Fd slave;
  slave.fd = ::open(slave_path_.c_str(), O_RDWR | O_NOCTTY | O_CLOEXEC);
  if (slave.fd < 0) fail("cannot open slave " + slave_path_);
  // Raw before anything flows: a fresh pty echoes and turns LF into CR LF.
  termios tio{};
  if (::tcgetattr(slave.fd, &tio) != 0) fail("tcgetattr " + slave_path_);
  ::cfmakeraw(&tio);
  tio.c_cc[VMIN] = 1;
  tio.c_cc[VTIME] = 0;
  ::cfsetspeed(&tio, B115200);
  if (::tcsetattr(slave.fd, TCSANOW, &tio) != 0) fail("tcsetattr " + slave_path_);

  master_ = std::make_unique<PtyMaster>(loop, master.release(), slave_path_);
  slave_fd_ = slave.release();
}

PtyPair::~PtyPair() {
  master_.reset();
  release_slave();
}

void PtyPair::release_slave() noexcept {
  if (slave_fd_ < 0) return;
  ::close(slave_fd_);
  slave_fd_ = -1;
}

}  // namespace imurig::rig
