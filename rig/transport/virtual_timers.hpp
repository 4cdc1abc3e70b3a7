// Timers on virtual time without Asio's reactor (docs/transport.md, "Time: one clock, two modes").
//
// Asio's waitable timers live in the epoll reactor: every wait, cancel and expiry is a system call
// (timerfd or eventfd, then epoll_wait on every poll), which on virtual time cost 30× more than
// the simulation itself. In virtual mode rig::Timer therefore keeps its waits here instead: a
// min-heap of (deadline, arming order), fired by EventLoop when the clock reaches them by posting
// the handler to the timer's executor. No reactor is ever created by a simulation, so
// io_context::poll() only runs posted handlers. Equal deadlines fire in the order they were
// armed: deterministic on every platform.
//
// Process-wide and single-threaded, like the virtual clock itself (rig_clock.hpp).
#pragma once

#include <cstdint>
#include <memory>
#include <optional>
#include <system_error>
#include <utility>

#include <boost/asio/any_io_executor.hpp>
#include <boost/asio/error.hpp>
#include <boost/asio/post.hpp>
#include <boost/system/error_code.hpp>

#include "rig/transport/rig_clock.hpp"

namespace imurig::rig::detail {

// A move-only type-erased wait handler (std::function needs copyable handlers).
class WaitHandler {
 public:
  virtual ~WaitHandler() = default;
  virtual void operator()(const boost::system::error_code& ec) = 0;
};

template <typename F>
class WaitHandlerOf final : public WaitHandler {
 public:
  explicit WaitHandlerOf(F f) : f_(std::move(f)) {}
  void operator()(const boost::system::error_code& ec) override { f_(ec); }

 private:
  F f_;
};

// One timer's pending wait. The queue holds it weakly: a destroyed or re-armed timer leaves a dead
// entry that is skipped.
struct VirtualWait {
  std::unique_ptr<WaitHandler> handler;
  boost::asio::any_io_executor executor;
};

// Schedules `wait` at `deadline`.
void schedule_virtual_wait(RigClock::time_point deadline, const std::shared_ptr<VirtualWait>& wait);

// Posts every live wait whose deadline is not after now; returns how many.
std::size_t fire_due_virtual_waits();

// The earliest live wait's deadline.
std::optional<RigClock::time_point> next_virtual_wait();

// Completes a wait (success or operation_aborted) by posting its handler.
inline void complete_wait(VirtualWait& wait, const boost::system::error_code& ec) {
  if (!wait.handler) return;
  boost::asio::post(wait.executor, [h = std::shared_ptr<WaitHandler>(std::move(wait.handler)),
                                    ec]() { (*h)(ec); });
}

}  // namespace imurig::rig::detail
