// An in-process, full-duplex byte pipe between the rig's driver and a simulated device, on the
// EventLoop's clock (docs/architecture.md, "Devices"): the test runs the real driver code through
// the same ByteStream interface as hardware.
//
// Each direction models a serial line: optional pacing at a baud rate (10 bits per byte, 8N1; a
// write completes when its last byte has left, and arrives whole at that instant), seeded byte
// corruption and drops, and link loss — silent (bytes vanish, as on a cut cable) or as a
// disconnect (operations fail with TransportErrc::kLinkDown, as when a USB device goes away).
#pragma once

#include <cstdint>
#include <memory>
#include <string>
#include <utility>

#include "rig/transport/byte_stream.hpp"

namespace imurig::rig {

struct LineFaults {
  double corrupt_rate = 0.0;  // probability per byte of a bit flip pattern (byte XOR non-zero)
  double drop_rate = 0.0;     // probability per byte of losing it
};

struct PipeConfig {
  double baud = 0.0;  // 0: no pacing (bytes arrive at the instant they are written)
  LineFaults host_to_device;
  LineFaults device_to_host;
  // Delivery latency of each write, both directions: a fixed part plus a seeded uniform jitter in
  // [0, latency_jitter] (a USB-serial adapter's polling and the host's scheduling). Bytes keep
  // their order: a chunk never overtakes the one before it. The writer's completion is unchanged.
  RigClock::duration latency{0};
  RigClock::duration latency_jitter{0};
  std::uint64_t seed = 1;
  std::string name = "sim";  // describe() gives "sim:<name>" and "sim:<name>/device"
};

enum class LinkLossKind { kSilent, kDisconnect };

class MemoryPipe {
 public:
  MemoryPipe(EventLoop& loop, PipeConfig config);
  ~MemoryPipe();
  MemoryPipe(const MemoryPipe&) = delete;
  MemoryPipe& operator=(const MemoryPipe&) = delete;

  // The two ends. They share the pipe's state and stay valid (closed) if the pipe goes first.
  std::unique_ptr<ByteStream> host_end();
  std::unique_ptr<ByteStream> device_end();

  void set_faults(LineFaults host_to_device, LineFaults device_to_host);
  // Link loss from now for `duration` of rig time (or until restore_link()).
  void lose_link(RigClock::duration duration, LinkLossKind kind = LinkLossKind::kSilent);
  void restore_link();
  bool link_up() const;

  // Byte counters per direction, after faults: what each side actually wrote.
  std::uint64_t bytes_host_to_device() const;
  std::uint64_t bytes_device_to_host() const;

  struct State;

 private:
  std::shared_ptr<State> state_;
};

}  // namespace imurig::rig
