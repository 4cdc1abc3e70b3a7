// The rig's one event loop: an io_context on RigClock (docs/architecture.md,
// "One clock, one event loop, one thread").
//
// Drivers offer blocking calls for the engine (identify(), move_relative(), download()) that run
// the loop until their answer arrives or their timeout passes: run_until(). Simulators are pure
// handlers on the same loop, so while the engine waits, the simulated devices run. Blocking calls
// are made from the top level only, never from inside a handler (run_until() is not re-entrant).
#pragma once

#include <functional>
#include <memory>
#include <optional>
#include <type_traits>
#include <utility>

#include <boost/asio/any_io_executor.hpp>
#include <boost/asio/io_context.hpp>
#include <boost/asio/post.hpp>

#include "rig/transport/rig_clock.hpp"
#include "rig/transport/virtual_timers.hpp"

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
// timeout and period in rig/ (never a steady_timer or a sleep). Asio's semantics: expires_at()
// and cancel() complete a pending wait with operation_aborted, destruction cancels.
//
// In virtual time the wait lives in rig/transport/virtual_timers.hpp (no reactor, no system
// calls); in scaled wall time it is an Asio waitable timer, created on first use.
class Timer {
 public:
  explicit Timer(EventLoop& loop) : executor_(loop.executor()) {}
  explicit Timer(const boost::asio::any_io_executor& executor) : executor_(executor) {}
  ~Timer() { cancel(); }
  Timer(const Timer&) = delete;
  Timer& operator=(const Timer&) = delete;

  void expires_after(RigClock::duration d) { expires_at(RigClock::now() + d); }
  void expires_at(RigClock::time_point t) {
    cancel_virtual();
    expiry_ = t;
    if (asio_) asio_->expires_at(t);
    detail::note_deadline(t);
  }
  RigClock::time_point expiry() const { return expiry_; }
  std::size_t cancel() {
    std::size_t n = cancel_virtual();
    if (asio_) n += asio_->cancel();
    return n;
  }

  // handler(boost::system::error_code): operation_aborted when cancelled.
  template <typename Handler>
  void async_wait(Handler&& handler) {
    if (time_mode() == TimeMode::kVirtual) {
      cancel_virtual();
      wait_ = std::make_shared<detail::VirtualWait>();
      wait_->handler = std::make_unique<detail::WaitHandlerOf<std::decay_t<Handler>>>(
          std::forward<Handler>(handler));
      wait_->executor = executor_;
      detail::schedule_virtual_wait(expiry_, wait_);
      return;
    }
    if (!asio_) {
      asio_.emplace(executor_);
      asio_->expires_at(expiry_);
    }
    asio_->async_wait(std::forward<Handler>(handler));
  }

 private:
  std::size_t cancel_virtual() {
    if (!wait_ || !wait_->handler) return 0;
    detail::complete_wait(*wait_, boost::asio::error::operation_aborted);
    wait_.reset();
    return 1;
  }

  boost::asio::any_io_executor executor_;
  RigClock::time_point expiry_{};
  std::shared_ptr<detail::VirtualWait> wait_;
  std::optional<AsioTimer> asio_;
};

}  // namespace imurig::rig
