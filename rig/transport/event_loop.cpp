#include "rig/transport/event_loop.hpp"

#include <algorithm>
#include <thread>

namespace imurig::rig {

namespace {
// Longest sleep of a paced virtual loop before it looks at its handlers again.
constexpr std::chrono::milliseconds kPacingSlice(20);
}  // namespace

std::size_t EventLoop::poll() {
  if (context_.stopped()) context_.restart();
  if (time_mode() == TimeMode::kVirtual) detail::fire_due_virtual_waits();
  return context_.poll();
}

bool EventLoop::run_until(const std::function<bool()>& done, RigClock::time_point deadline) {
  if (time_mode() == TimeMode::kVirtual) {
    for (;;) {
      if (done()) return true;
      if (poll() > 0) continue;
      if (RigClock::now() >= deadline) return done();  // handlers due at the deadline have run
      // Idle: nothing can happen before the next armed deadline, so jump there (or to our own
      // deadline, which is a timeout). With neither, nothing can ever happen.
      const auto next = detail::next_virtual_wait();
      if (!next && deadline == RigClock::time_point::max()) return done();
      const RigClock::time_point target = next ? std::min(*next, deadline) : deadline;
      // Paced virtual time: wait for the wall clock, in slices, so that work arriving meanwhile
      // (none in a closed simulation) is still served before time moves.
      if (const auto wait = detail::pacing_wait(target); wait.count() > 0) {
        std::this_thread::sleep_for(std::min<std::chrono::nanoseconds>(wait, kPacingSlice));
        continue;
      }
      detail::advance_to(target);
    }
  }
  // Scaled wall time: block in the reactor for at most a short slice so done() is re-checked.
  const auto slice = std::chrono::milliseconds(20);
  for (;;) {
    if (done()) return true;
    const auto now = RigClock::now();
    if (now >= deadline) return false;
    if (context_.stopped()) context_.restart();
    const auto left = std::chrono::duration_cast<std::chrono::nanoseconds>(
        RigWaitTraits::to_wait_duration(deadline - now));
    const auto wait = std::min<std::chrono::nanoseconds>(slice, left);
    // With no outstanding work run_one_for returns at once; only time passing can help then.
    if (context_.run_one_for(wait) == 0 && context_.stopped()) std::this_thread::sleep_for(wait);
  }
}

void EventLoop::run_for(RigClock::duration d) {
  const auto end = RigClock::now() + d;
  run_until([] { return false; }, end);
  if (time_mode() == TimeMode::kVirtual) detail::advance_to(end);
}

}  // namespace imurig::rig
