// A pseudo-terminal pair: the slave is a device path (/dev/pts/N) that any serial client opens as
// if it were a USB serial port (SerialStream, or another program); the master is a ByteStream on
// the EventLoop, the device side, where a simulator reads commands and writes replies. Used by
// the serial-path tests and by `rig sim`, which presents simulated devices to a separate process.
//
// Both sides are raw (cfmakeraw on the slave: no echo, no line editing, no CR/LF translation),
// so the bytes arrive exactly as written.
//
// The pair keeps its own slave file descriptor open. Without it, the master reads EIO whenever no
// client has the slave open — before the first client connects and between reconnects — which a
// simulator would see as a dead link. The cost: closing the client does not reach the master.
// release_slave() gives the held descriptor up when a simulator wants to see its client leave
// (master reads then fail with TransportErrc::kLinkDown while no client has the slave open).
// Destroying the pair closes the master; a client still open then reads end-of-file
// (TransportErrc::kClosed) and its writes fail with kLinkDown.
#pragma once

#include <memory>
#include <string>

#include "rig/transport/byte_stream.hpp"

namespace imurig::rig {

class PtyPair {
 public:
  // Opens the pair. Throws std::system_error naming the failing call and the OS reason, and
  // std::logic_error in virtual time (a pty needs scaled wall time, docs/transport.md).
  explicit PtyPair(EventLoop& loop);
  ~PtyPair();
  PtyPair(const PtyPair&) = delete;
  PtyPair& operator=(const PtyPair&) = delete;

  // Where a client opens the device: "/dev/pts/3".
  const std::string& slave_path() const noexcept { return slave_path_; }
  // The device side. describe(): "pty:/dev/pts/3 (master)".
  ByteStream& master() noexcept { return *master_; }

  // Closes the pair's own slave descriptor (see above). Idempotent.
  void release_slave() noexcept;
  bool holds_slave() const noexcept { return slave_fd_ >= 0; }

 private:
  std::string slave_path_;
  int slave_fd_ = -1;
  std::unique_ptr<ByteStream> master_;
};

}  // namespace imurig::rig
