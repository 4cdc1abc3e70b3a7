// A bidirectional byte stream: a serial port, a pty, or one end of an in-process pipe to a
// simulator (simulators are reached through the same byte stream as hardware: docs/architecture.md,
// "Devices").
//
// Asynchronous operations complete on the EventLoop that created the stream. At most one read and
// one write may be outstanding at a time; buffers must stay valid until the handler runs. Failures
// are values (std::error_code, transport_errc below or the OS's), never exceptions.
#pragma once

#include <cstddef>
#include <cstdint>
#include <functional>
#include <span>
#include <string>
#include <system_error>

#include "rig/transport/event_loop.hpp"

namespace imurig::rig {

enum class TransportErrc {
  kTimeout = 1,  // nothing (or not everything) happened before the timeout
  kAborted,      // the operation was cancelled
  kClosed,       // the stream is closed, or the peer closed it
  kLinkDown,     // the link went away (USB unplugged, simulated link loss)
};
const std::error_category& transport_category() noexcept;
std::error_code make_error_code(TransportErrc e) noexcept;

using IoHandler = std::function<void(const std::error_code& error, std::size_t bytes)>;

class ByteStream {
 public:
  virtual ~ByteStream() = default;

  // Completes with at least one byte read, or with an error.
  virtual void async_read_some(std::span<std::uint8_t> buffer, IoHandler handler) = 0;
  // Completes when every byte of `data` has been handed to the link, or with an error.
  virtual void async_write(std::span<const std::uint8_t> data, IoHandler handler) = 0;
  // Outstanding operations complete with TransportErrc::kAborted.
  virtual void cancel() = 0;
  virtual void close() = 0;
  virtual bool is_open() const = 0;
  // What this stream is, for messages: "serial:///dev/ttyACM0?baud=115200", "sim:module".
  virtual std::string describe() const = 0;
};

// Blocking helpers for the engine thread (not for use inside handlers): they run the loop until
// the operation completes or `timeout` of rig time passes. On timeout the operation is cancelled
// and the result is TransportErrc::kTimeout; the stream stays usable.
struct IoResult {
  std::error_code error;
  std::size_t bytes = 0;
};
IoResult read_some(EventLoop& loop, ByteStream& stream, std::span<std::uint8_t> buffer,
                   RigClock::duration timeout);
IoResult write_all(EventLoop& loop, ByteStream& stream, std::span<const std::uint8_t> data,
                   RigClock::duration timeout);

}  // namespace imurig::rig

template <>
struct std::is_error_code_enum<imurig::rig::TransportErrc> : std::true_type {};
