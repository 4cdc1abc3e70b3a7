// The rig's one event loop: an io_context on RigClock (design.md §3).
//
// Drivers offer blocking calls for the engine (identify(), move_relative(), download()) that run
// the loop until their answer arrives or their timeout passes: run_until(). Simulators are pure
// handlers on the same loop, so while the engine waits, the simulated devices run. Blocking calls
// are made from the top level only, never from inside a handler (run_until() is not re-entrant).
#pragma once

#include <functional>
#include <utility>

#include <boost/asio/any_io_executor.hpp>
#include <boost/asio/io_context.hpp>
#include <boost/asio/post.hpp>

#include "rig/transport/rig_clock.hpp"

namespace imurig::rig {

class EventLoop {
 public:
  EventLoop() = default;
  EventLoop(const EventLoop&) = delete;
  EventLoop& operator=(const EventLoop&) = delete;

  boost::asio::io_context& context() noexcept { return context_; }
  boost::asio::any_io_executor executor() noexcept { return context_.get_executor(); }
  static RigClock::time_point now() noexcept { return RigClock::now(); }

  // Runs handlers (and, in virtual time, advances the clock) until done() is true or `deadline`
  // passes. Returns done(). In virtual time it also returns when nothing is left that could ever
  // run (no ready handler, no armed timer): waiting longer cannot change anything.
  bool run_until(const std::function<bool()>& done,
                 RigClock::time_point deadline = RigClock::time_point::max());

  // Runs handlers for `d` of rig time.
  void run_for(RigClock::duration d);

  // Runs every handler that is ready now, without advancing time.
  std::size_t poll();

  template <typename Handler>
  void post(Handler&& handler) {
    boost::asio::post(context_, std::forward<Handler>(handler));
  }

 private:
  boost::asio::io_context context_{1};
};

// A waitable timer on RigClock whose deadlines the virtual clock knows about. Use it for every
// timeout and period in rig/ (never a steady_timer or a sleep).
class Timer {
 public:
  explicit Timer(EventLoop& loop) : timer_(loop.context()) {}
  explicit Timer(const boost::asio::any_io_executor& executor) : timer_(executor) {}

  void expires_after(RigClock::duration d) { expires_at(RigClock::now() + d); }
  void expires_at(RigClock::time_point t) {
    timer_.expires_at(t);
    detail::note_deadline(t);
  }
  RigClock::time_point expiry() const { return timer_.expiry(); }
  std::size_t cancel() { return timer_.cancel(); }

  // handler(boost::system::error_code): operation_aborted when cancelled.
  template <typename Handler>
  void async_wait(Handler&& handler) {
    timer_.async_wait(std::forward<Handler>(handler));
  }

 private:
  AsioTimer timer_;
};

}  // namespace imurig::rig
