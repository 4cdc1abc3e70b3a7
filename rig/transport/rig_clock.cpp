#include "rig/transport/rig_clock.hpp"

#include <algorithm>
#include <cmath>
#include <functional>
#include <queue>
#include <stdexcept>
#include <vector>

namespace imurig::rig {
namespace {

struct ClockState {
  TimeMode mode = TimeMode::kVirtual;
  double scale = 1.0;
  double pace = 0.0;  // virtual mode: 0 unpaced, else virtual seconds per wall second
  std::chrono::steady_clock::time_point wall_start = std::chrono::steady_clock::now();
  RigClock::time_point virtual_now{};
  // Min-heap of armed deadlines. Cancelled timers leave stale entries; jumping to one is harmless
  // (time moves forward to an instant at which nothing happens).
  std::priority_queue<RigClock::time_point, std::vector<RigClock::time_point>, std::greater<>>
      deadlines;
};

ClockState& state() {
  static ClockState s;
  return s;
}

}  // namespace

RigClock::time_point RigClock::now() noexcept {
  const auto& s = state();
  if (s.mode == TimeMode::kVirtual) return s.virtual_now;
  const auto wall = std::chrono::steady_clock::now() - s.wall_start;
  const auto scaled = std::chrono::duration<double, std::nano>(wall) * s.scale;
  return time_point(std::chrono::duration_cast<duration>(scaled));
}

void set_time_mode(TimeMode mode, double time_scale) {
  // Infinite or NaN scales would make every scaled deadline the same instant (a busy loop).
  if (!(time_scale > 0.0) || !std::isfinite(time_scale)) {
    throw std::invalid_argument("time scale must be finite and > 0");
  }
  auto& s = state();
  s.mode = mode;
  s.scale = time_scale;
  s.pace = 0.0;
  s.wall_start = std::chrono::steady_clock::now();
  s.virtual_now = {};
  s.deadlines = {};
}

void set_paced_virtual_time(double time_scale) {
  if (!(time_scale > 0.0) || !std::isfinite(time_scale)) {
    throw std::invalid_argument("paced virtual time: the time scale must be finite and > 0");
  }
  set_time_mode(TimeMode::kVirtual, time_scale);
  state().pace = time_scale;
}

double virtual_pace() noexcept {
  return state().pace;
}

TimeMode time_mode() noexcept {
  return state().mode;
}
double time_scale() noexcept {
  return state().scale;
}

double seconds_since_start(RigClock::time_point t) noexcept {
  return std::chrono::duration<double>(t.time_since_epoch()).count();
}

std::int64_t to_ns(RigClock::time_point t) noexcept {
  return t.time_since_epoch().count();
}

namespace detail {

void note_deadline(RigClock::time_point deadline) {
  auto& s = state();
  if (s.mode == TimeMode::kVirtual && deadline > s.virtual_now) s.deadlines.push(deadline);
}

std::optional<RigClock::time_point> next_deadline() {
  auto& s = state();
  while (!s.deadlines.empty() && s.deadlines.top() <= s.virtual_now) s.deadlines.pop();
  if (s.deadlines.empty()) return std::nullopt;
  return s.deadlines.top();
}

void advance_to(RigClock::time_point t) {
  auto& s = state();
  if (t > s.virtual_now) s.virtual_now = t;
}

std::chrono::nanoseconds pacing_wait(RigClock::time_point t) {
  const auto& s = state();
  if (s.mode != TimeMode::kVirtual || s.pace <= 0.0) return std::chrono::nanoseconds(0);
  const std::chrono::duration<double, std::nano> due(
      static_cast<double>(t.time_since_epoch().count()) / s.pace);
  const auto elapsed = std::chrono::steady_clock::now() - s.wall_start;
  const auto left = std::chrono::duration_cast<std::chrono::nanoseconds>(due - elapsed);
  return std::max(left, std::chrono::nanoseconds(0));
}

}  // namespace detail

std::chrono::nanoseconds RigWaitTraits::to_wait_duration(const RigClock::duration& d) {
  const auto& s = state();
  if (s.mode == TimeMode::kVirtual) return std::chrono::nanoseconds(0);
  if (d <= RigClock::duration::zero()) return std::chrono::nanoseconds(0);
  return std::chrono::duration_cast<std::chrono::nanoseconds>(
      std::chrono::duration<double, std::nano>(d) / s.scale);
}

std::chrono::nanoseconds RigWaitTraits::to_wait_duration(const RigClock::time_point& t) {
  return to_wait_duration(t - RigClock::now());
}

}  // namespace imurig::rig
