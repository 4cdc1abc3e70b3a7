// The one clock of the rig (docs/transport.md, "Time: one clock, two modes"). Every timeout, period
// and phase duration in rig/ is measured on RigClock, through rig::Timer.
//
// Two modes, chosen once per process before any EventLoop runs:
//  - kVirtual: time stands still while handlers are ready; when none is, the EventLoop jumps the
//    clock to the earliest armed timer deadline. Simulators never sleep, and a seeded simulation is
//    bit-identical from run to run (a 600 s run simulates in well under a second).
//  - kScaledWall: steady_clock, sped up by a scale factor (1 = real time, for hardware; N for a
//    `rig sim` process reached over ptys).
//
// Asio's waitable timers need a clock with a static now(), so the clock state is process-wide. It
// is not thread-safe: all rig I/O runs on one thread (one io_context; docs/architecture.md,
// "One clock, one event loop, one thread").
#pragma once

#include <chrono>
#include <cstdint>
#include <optional>

#include <boost/asio/basic_waitable_timer.hpp>
#include <boost/asio/wait_traits.hpp>

namespace imurig::rig {

enum class TimeMode { kVirtual, kScaledWall };

struct RigClock {
  using rep = std::int64_t;
  using period = std::nano;
  using duration = std::chrono::nanoseconds;
  using time_point = std::chrono::time_point<RigClock, duration>;
  static constexpr bool is_steady = true;

  static time_point now() noexcept;
};

// Selects the process's time mode and restarts its clock at zero. `time_scale` (> 0) applies to
// kScaledWall only. Call before creating timers; calling it while timers are armed is a logic
// error.
void set_time_mode(TimeMode mode, double time_scale = 1.0);
TimeMode time_mode() noexcept;
double time_scale() noexcept;

// Virtual time paced against the wall clock, for a whole simulated rig in one process run at a
// time scale (`rig run --sim --time-scale N`, docs/robustness.md): time_mode() is kVirtual, so
// time stands still while handlers are ready and a timeout can only expire when nothing else
// can happen — a loaded host slows the simulation down instead of turning into device faults.
// An idle loop waits until the wall clock, sped up by `time_scale` (> 0, finite), reaches the next
// deadline before jumping there, so an unloaded host still runs at N × real time.
void set_paced_virtual_time(double time_scale);
// The pace of virtual time (0: unpaced, jumps at once).
double virtual_pace() noexcept;

// Seconds since the clock's start, for logs and records.
double seconds_since_start(RigClock::time_point t) noexcept;
std::int64_t to_ns(RigClock::time_point t) noexcept;

namespace detail {
// Virtual mode: every armed deadline is noted here so the loop knows where to jump.
void note_deadline(RigClock::time_point deadline);
// The earliest noted deadline later than now, if any.
std::optional<RigClock::time_point> next_deadline();
// Advances virtual time to `t` (no-op if t is not later than now).
void advance_to(RigClock::time_point t);
// Paced virtual time: how much longer the wall clock needs until virtual time `t` is due (zero
// when unpaced or already late).
std::chrono::nanoseconds pacing_wait(RigClock::time_point t);
}  // namespace detail

// How long Asio's reactor really blocks for a timer that is `d` away on RigClock: nothing in
// virtual mode (the loop advances time itself), d / scale in scaled wall time.
struct RigWaitTraits {
  static std::chrono::nanoseconds to_wait_duration(const RigClock::duration& d);
  static std::chrono::nanoseconds to_wait_duration(const RigClock::time_point& t);
};

using AsioTimer = boost::asio::basic_waitable_timer<RigClock, RigWaitTraits>;

}  // namespace imurig::rig
