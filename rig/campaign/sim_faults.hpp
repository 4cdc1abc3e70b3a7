// Faults injected into a simulated campaign (`rig run --sim --faults …`, for the engine's fault
// tests): each fires once, on the first attempt of the run it names, through the simulators — so
// the real drivers, the recorder and the engine's policy meet them exactly as on the bench.
//
//   stall:N         the stage stalls 5 s into the first rotation of run N (Zaber FS)
//   link-loss:N     the module's link goes silent for 2 s during run N's download
//   module-reset:N  the module loses power for 1 s, 5 s into the first rotation of run N
//   disconnect:N    the module's USB link is gone (kDisconnect) 5 s into run N's rotation
#pragma once

#include <functional>
#include <string>
#include <string_view>
#include <vector>

#include "rig/campaign/engine_events.hpp"
#include "rig/sim/sim_rig.hpp"
#include "rig/transport/event_loop.hpp"

namespace imurig::campaign {

struct SimFault {
  enum class Kind { kStall, kLinkLoss, kModuleReset, kDisconnect };
  Kind kind = Kind::kStall;
  int run = 1;  // campaign run number, 1-based
};

/// "stall:3,link-loss:2"; throws std::invalid_argument naming the bad item and the known kinds.
std::vector<SimFault> parse_sim_faults(std::string_view text);

/// "stall", "link-loss", "module-reset", "disconnect".
std::string_view to_string(SimFault::Kind kind);

/// Fires the faults from the engine's records (subscribe it to the engine). Each fault, when it
/// fires, is recorded as an `injected_fault` event (EngineEvent::Kind::kInjectedFault) through
/// the recorder (SimSession::make_engine sets CampaignEngine::record), so even a fault the rig
/// rides out leaves an event row.
class SimFaultInjector final : public EngineSubscriber {
 public:
  using Recorder = std::function<void(EngineEvent)>;

  SimFaultInjector(rig::EventLoop& loop, sim::SimRig& rig, std::vector<SimFault> faults);
  void on_event(const EngineEvent& event) override;
  void set_recorder(Recorder recorder) { recorder_ = std::move(recorder); }
  /// Faults armed (their trigger was seen).
  int fired() const { return fired_; }
  /// Faults that actually happened (a delayed one can be cancelled by the end of its phase).
  int injected() const { return injected_; }

 private:
  void note_injected(const EngineEvent& trigger, const SimFault& fault);

  rig::EventLoop& loop_;
  sim::SimRig& rig_;
  std::vector<SimFault> faults_;
  std::vector<bool> done_;
  rig::Timer timer_;
  int fired_ = 0;
  int injected_ = 0;
  Recorder recorder_;
};

}  // namespace imurig::campaign
