#include "rig/sim/qemu/motion_feeder.hpp"

#include <cmath>

namespace imurig::sim {

mps2::MotionStep motion_step(const TurntableWorld& world, double t_s) {
  const WorldState w = world.state(t_s);
  mps2::MotionStep s;
  s.sim_time_us = static_cast<std::uint64_t>(std::llround(std::max(0.0, t_s) * 1e6));
  for (int i = 0; i < 3; ++i) {
    s.omega_b_rps[i] = static_cast<float>(w.omega_b[i]);
    s.specific_force_b_mps2[i] = static_cast<float>(w.specific_force_b[i]);
    s.field_b_uT[i] = static_cast<float>(w.field_b_uT[i]);
  }
  return s;
}

MotionFeeder::MotionFeeder(rig::EventLoop& loop, rig::ByteStream& port, const TurntableWorld& world,
                           std::chrono::milliseconds period)
    : loop_(loop), port_(port), world_(world), period_(period), timer_(loop) {
  next_ = rig::RigClock::now();
  send();
  arm();
}

MotionFeeder::~MotionFeeder() {
  *alive_ = false;
  stopped_ = true;
  timer_.cancel();
}

void MotionFeeder::arm() {
  next_ += period_;
  timer_.expires_at(next_);
  timer_.async_wait([this, alive = alive_](const boost::system::error_code& ec) {
    if (ec || !*alive || stopped_) return;
    send();
    arm();
  });
}

void MotionFeeder::send() {
  if (writing_) {
    ++skipped_;
    return;
  }
  const mps2::MotionStep step = motion_step(world_, rig::seconds_since_start(rig::RigClock::now()));
  const std::size_t n = mps2::encode_motion_step(step, buffer_);
  writing_ = true;
  port_.async_write(std::span<const std::uint8_t>(buffer_.data(), n),
                    [this, alive = alive_](const std::error_code& ec, std::size_t) {
                      if (!*alive) return;
                      writing_ = false;
                      if (ec) {
                        error_ = ec;
                      } else {
                        ++sent_;
                      }
                    });
}

}  // namespace imurig::sim
