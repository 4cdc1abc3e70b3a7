// The host side of the QEMU module's motion feed (firmware-protocol/qemu-mps2/motion_feed.hpp):
// every `period` of rig time it samples the turntable world — the simulated stage's trajectory
// seen by the sensor on the table — and writes one step (body rate, specific force, field, the
// rig time) to the board's second UART. The image's BNO055 register model holds the newest step,
// so what the firmware records follows the table's real motion. A step is skipped (and counted)
// while the previous one is still being written.
#pragma once

#include <array>
#include <chrono>
#include <cstdint>
#include <memory>
#include <system_error>

#include "firmware-protocol/qemu-mps2/motion_feed.hpp"
#include "rig/sim/turntable_world.hpp"
#include "rig/transport/byte_stream.hpp"
#include "rig/transport/event_loop.hpp"

namespace imurig::sim {

/// One step of the feed from the world's truth at `t_s` (world time in seconds).
mps2::MotionStep motion_step(const TurntableWorld& world, double t_s);

class MotionFeeder {
 public:
  /// `port` (the feed UART's pty) and `world` must outlive the feeder. Starts at once.
  MotionFeeder(rig::EventLoop& loop, rig::ByteStream& port, const TurntableWorld& world,
               std::chrono::milliseconds period = std::chrono::milliseconds(10));
  ~MotionFeeder();
  MotionFeeder(const MotionFeeder&) = delete;
  MotionFeeder& operator=(const MotionFeeder&) = delete;

  std::uint64_t steps_sent() const { return sent_; }
  std::uint64_t steps_skipped() const { return skipped_; }
  /// The last write error (empty while the port works).
  const std::error_code& error() const { return error_; }

 private:
  void arm();
  void send();

  rig::EventLoop& loop_;
  rig::ByteStream& port_;
  const TurntableWorld& world_;
  std::chrono::milliseconds period_;
  rig::Timer timer_;
  rig::RigClock::time_point next_;
  std::array<std::uint8_t, mps2::kFeedEncodedSize> buffer_{};
  bool writing_ = false;
  bool stopped_ = false;
  std::uint64_t sent_ = 0;
  std::uint64_t skipped_ = 0;
  std::error_code error_;
  std::shared_ptr<bool> alive_ = std::make_shared<bool>(true);  // handlers outlive the feeder
};

}  // namespace imurig::sim
