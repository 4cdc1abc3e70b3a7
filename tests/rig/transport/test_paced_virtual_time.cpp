// Paced virtual time (rig_clock.hpp, docs/robustness.md): an in-process simulation at a time
// scale keeps the virtual clock's rule that time stands still while handlers run, so a host that
// is slow (loaded) delays the simulation instead of expiring its timeouts.
#include <gtest/gtest.h>

#include <chrono>
#include <limits>
#include <stdexcept>
#include <thread>

#include "rig/transport/event_loop.hpp"

namespace imurig::rig {
namespace {

using namespace std::chrono_literals;

TEST(PacedVirtualTime, TimeDoesNotMoveWhileAHandlerBurnsWallTime) {
  set_paced_virtual_time(1000.0);  // 1 ms of wall time is 1 s of rig time
  EventLoop loop;
  Timer timeout(loop);
  Timer reply(loop);
  bool timed_out = false;
  bool replied = false;
  timeout.expires_after(200ms);
  timeout.async_wait([&](auto ec) { timed_out = !ec; });
  reply.expires_after(10ms);
  reply.async_wait([&](auto ec) {
    if (ec) return;
    std::this_thread::sleep_for(5ms);  // 5 s at this scale, were the clock scaled wall time
    replied = true;
  });
  EXPECT_TRUE(loop.run_until([&] { return replied; }));
  EXPECT_FALSE(timed_out) << "the slow handler ran at virtual 10 ms; the timeout is at 200 ms";
  EXPECT_EQ(to_ns(RigClock::now()), 10'000'000);
  EXPECT_EQ(time_mode(), TimeMode::kVirtual);
  set_time_mode(TimeMode::kVirtual);
  EXPECT_EQ(virtual_pace(), 0.0) << "set_time_mode ends the pacing";
}

TEST(PacedVirtualTime, AnIdleLoopWaitsForTheWallClock) {
  set_paced_virtual_time(100.0);
  const auto wall_start = std::chrono::steady_clock::now();
  EventLoop loop;
  loop.run_for(2s);  // 20 ms of wall time at 100 ×
  EXPECT_EQ(to_ns(RigClock::now()), 2'000'000'000);
  EXPECT_GE(std::chrono::steady_clock::now() - wall_start, 19ms);
  set_time_mode(TimeMode::kVirtual);
}

TEST(PacedVirtualTime, RefusesANonFiniteOrNonPositiveScale) {
  EXPECT_THROW(set_paced_virtual_time(0.0), std::invalid_argument);
  EXPECT_THROW(set_paced_virtual_time(-1.0), std::invalid_argument);
  EXPECT_THROW(set_paced_virtual_time(std::numeric_limits<double>::infinity()),
               std::invalid_argument);
  EXPECT_THROW(set_paced_virtual_time(std::numeric_limits<double>::quiet_NaN()),
               std::invalid_argument);
  set_time_mode(TimeMode::kVirtual);
}

}  // namespace
}  // namespace imurig::rig
