// The simulated module's CPU time: the instant (on RigClock) at which the firmware code now
// running has arrived. A slice of firmware runs inside one EventLoop handler at rig time T;
// every simulated hardware call advances the cursor by what the operation costs on the Due, so
// the firmware's clock reads advance as on the board and the slice ends at T + its cost
// (simulated_module.hpp, "Costs").
#pragma once

#include <chrono>

#include "rig/transport/rig_clock.hpp"

namespace imurig::sim {

class SimCpu {
 public:
  rig::RigClock::time_point now() const { return cursor_; }
  void set(rig::RigClock::time_point t) { cursor_ = t; }
  void charge(std::chrono::nanoseconds d) {
    if (d.count() > 0) cursor_ += d;
  }

 private:
  rig::RigClock::time_point cursor_{};
};

}  // namespace imurig::sim
