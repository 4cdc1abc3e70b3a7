// ByteStream over a serial port: Boost.Asio serial_port on the EventLoop's io_context
// (docs/transport.md, "Serial ports"). Works on real ports (/dev/ttyACM*, /dev/ttyUSB*) and on
// pseudo-terminal slaves (/dev/pts/N), which libserialport cannot open (docs/module-hardware.md,
// "The host's serial stack").
//
// On open the port is put in raw mode (cfmakeraw, VMIN = 1, VTIME = 0: reads return what has
// arrived, never a premature end-of-file), marked close-on-exec and exclusive (TIOCEXCL: a second
// open by another non-root process fails with EBUSY instead of stealing bytes), then the line
// settings are applied (on a pty only those a pty has: no data bits, no parity) and DTR is set or
// cleared. Asio has no DTR option, so DTR goes through ioctl(TIOCMBIS/TIOCMBIC) on the native
// handle; ports without modem lines (ptys) ignore it.
//
// Errors of completed operations are mapped to TransportErrc where the rig must react to them:
// cancel() → kAborted, close() → kClosed, end-of-file (the peer hung up: a pty master closed, or a
// USB device unplugged) → kClosed, EIO/ENXIO/ENODEV (device gone while writing) → kLinkDown; any
// other OS error is passed through as a std::system_category error.
#pragma once

#include <cstddef>
#include <cstdint>
#include <memory>
#include <span>
#include <stdexcept>
#include <string>
#include <system_error>
#include <utility>

#include <boost/asio/buffer.hpp>
#include <boost/asio/post.hpp>
#include <boost/asio/serial_port.hpp>
#include <boost/asio/write.hpp>
#include <boost/system/error_code.hpp>

#include "rig/transport/byte_stream.hpp"
#include "rig/transport/serial_settings.hpp"

namespace imurig::rig {

// Opening or configuring a port failed. what() names the port, the step and the OS reason, with
// a hint for the common cases (missing device, permissions, port busy); code() is the OS error.
class SerialPortError : public std::system_error {
 public:
  SerialPortError(std::error_code code, std::string message)
      : std::system_error(code), message_(std::move(message)) {}
  const char* what() const noexcept override { return message_.c_str(); }

 private:
  std::string message_;
};

namespace detail {

// Boost.Asio completion error → the rig's error. `closed_locally`: close() was called on the
// stream, so an aborted operation reports kClosed rather than kAborted.
std::error_code to_transport_error(const boost::system::error_code& ec, bool closed_locally);

// The ByteStream part shared by the serial port and the pty master (any Asio stream object on a
// file descriptor). The Asio object lives in a shared core that every pending handler keeps
// alive, so destroying the stream with operations outstanding is safe: they complete later with
// kClosed.
template <typename AsioObject>
class AsioStream : public ByteStream {
 public:
  AsioStream(const AsioStream&) = delete;
  AsioStream& operator=(const AsioStream&) = delete;
  ~AsioStream() override { close(); }

  void async_read_some(std::span<std::uint8_t> buffer, IoHandler handler) override {
    if (!core_->io.is_open()) return fail_later(std::move(handler));
    core_->io.async_read_some(boost::asio::buffer(buffer.data(), buffer.size()),
                              [core = core_, handler = std::move(handler)](
                                  const boost::system::error_code& ec, std::size_t n) {
                                handler(to_transport_error(ec, core->closed), n);
                              });
  }

  void async_write(std::span<const std::uint8_t> data, IoHandler handler) override {
    if (!core_->io.is_open()) return fail_later(std::move(handler));
    boost::asio::async_write(core_->io, boost::asio::buffer(data.data(), data.size()),
                             [core = core_, handler = std::move(handler)](
                                 const boost::system::error_code& ec, std::size_t n) {
                               handler(to_transport_error(ec, core->closed), n);
                             });
  }

  void cancel() override {
    boost::system::error_code ignored;
    if (core_->io.is_open()) core_->io.cancel(ignored);
  }

  void close() override {
    if (!core_->io.is_open()) return;
    core_->closed = true;
    boost::system::error_code ignored;
    core_->io.close(ignored);
  }

  bool is_open() const override { return core_->io.is_open(); }
  std::string describe() const override { return description_; }

  // The file descriptor, for termios calls Asio does not wrap (tcdrain, TIOCM*); -1 when closed.
  int native_handle() noexcept { return core_->io.is_open() ? core_->io.native_handle() : -1; }

 protected:
  AsioStream(EventLoop& loop, std::string description)
      : core_(std::make_shared<Core>(loop)), description_(std::move(description)) {}

  AsioObject& io() noexcept { return core_->io; }

 private:
  struct Core {
    explicit Core(EventLoop& loop) : io(loop.context()) {}
    AsioObject io;
    bool closed = false;
  };

  void fail_later(IoHandler handler) {
    boost::asio::post(core_->io.get_executor(), [handler = std::move(handler)] {
      handler(make_error_code(TransportErrc::kClosed), 0);
    });
  }

  std::shared_ptr<Core> core_;
  std::string description_;
};

}  // namespace detail

class SerialStream final : public detail::AsioStream<boost::asio::serial_port> {
 public:
  // Opens settings.path and applies the settings. Throws std::invalid_argument for invalid
  // settings (1200 baud included: it erases an Arduino Due), std::logic_error in virtual time
  // (a port needs scaled wall time, docs/transport.md) and SerialPortError when the OS refuses
  // the open or a setting.
  SerialStream(EventLoop& loop, SerialSettings settings);

  const SerialSettings& settings() const noexcept { return settings_; }

  // Sets or clears DTR. A port without modem control lines (a pty) accepts and ignores it.
  std::error_code set_dtr(bool on);
  // False for ports without modem control lines (ptys): DTR and RTS do not exist there.
  bool has_modem_lines() const noexcept { return modem_lines_; }
  // True for a pty slave: it has no line, so data bits and parity are not applied (always 8N;
  // Linux refuses anything else on a pty) and the baud rate has no effect.
  bool is_pseudo_terminal() const noexcept { return pseudo_terminal_; }

 private:
  void configure();

  SerialSettings settings_;
  bool modem_lines_ = true;
  bool pseudo_terminal_ = false;
};

// open_serial(loop, settings) = std::make_unique<SerialStream>(loop, settings), same errors.
std::unique_ptr<SerialStream> open_serial(EventLoop& loop, const SerialSettings& settings);

}  // namespace imurig::rig
