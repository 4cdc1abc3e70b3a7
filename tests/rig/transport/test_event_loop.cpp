#include <gtest/gtest.h>

#include <chrono>
#include <vector>

#include "rig/transport/event_loop.hpp"

namespace imurig::rig {
namespace {

using namespace std::chrono_literals;

TEST(EventLoop, VirtualTimeJumpsToTimerDeadlinesInOrder) {
  set_time_mode(TimeMode::kVirtual);
  EventLoop loop;
  std::vector<std::pair<int, std::int64_t>> fired;
  Timer late(loop), early(loop);
  late.expires_after(600s);
  early.expires_after(10ms);
  late.async_wait([&](auto ec) {
    if (!ec) fired.emplace_back(2, to_ns(RigClock::now()));
  });
  early.async_wait([&](auto ec) {
    if (!ec) fired.emplace_back(1, to_ns(RigClock::now()));
  });
  EXPECT_TRUE(loop.run_until([&] { return fired.size() == 2; }));
  ASSERT_EQ(fired.size(), 2u);
  EXPECT_EQ(fired[0], std::make_pair(1, std::int64_t{10'000'000}));
  EXPECT_EQ(fired[1], std::make_pair(2, std::int64_t{600'000'000'000}));
}

TEST(EventLoop, RunUntilStopsAtItsDeadlineWithoutSkippingPastIt) {
  set_time_mode(TimeMode::kVirtual);
  EventLoop loop;
  Timer timer(loop);
  bool fired = false;
  timer.expires_after(5s);
  timer.async_wait([&](auto ec) { fired = !ec; });
  EXPECT_FALSE(loop.run_until([&] { return fired; }, RigClock::now() + 2s));
  EXPECT_EQ(to_ns(RigClock::now()), 2'000'000'000);
  EXPECT_TRUE(loop.run_until([&] { return fired; }));
  EXPECT_EQ(to_ns(RigClock::now()), 5'000'000'000);
}

TEST(EventLoop, RunUntilReturnsWhenNothingCanEverHappen) {
  set_time_mode(TimeMode::kVirtual);
  EventLoop loop;
  EXPECT_FALSE(loop.run_until([] { return false; }));
  EXPECT_EQ(to_ns(RigClock::now()), 0);
}

TEST(EventLoop, PeriodicTimerKeepsExactVirtualPeriod) {
  set_time_mode(TimeMode::kVirtual);
  EventLoop loop;
  Timer timer(loop);
  int ticks = 0;
  std::function<void()> arm = [&] {
    timer.expires_at(timer.expiry() + 10ms);
    timer.async_wait([&](auto ec) {
      if (ec) return;
      ++ticks;
      EXPECT_EQ(to_ns(RigClock::now()), std::int64_t{ticks} * 10'000'000);
      arm();
    });
  };
  timer.expires_at(RigClock::now());
  arm();
  loop.run_for(1s);
  EXPECT_EQ(ticks, 100);
  timer.cancel();
  loop.poll();
}

TEST(EventLoop, ScaledWallTimeRunsFasterThanWallClock) {
  set_time_mode(TimeMode::kScaledWall, 1000.0);
  EventLoop loop;
  Timer timer(loop);
  bool fired = false;
  timer.expires_after(2s);  // 2 ms of wall time
  timer.async_wait([&](auto ec) { fired = !ec; });
  EXPECT_TRUE(loop.run_until([&] { return fired; }, RigClock::now() + 60s));
  EXPECT_GE(to_ns(RigClock::now()), 2'000'000'000);
  set_time_mode(TimeMode::kVirtual);
}

}  // namespace
}  // namespace imurig::rig
