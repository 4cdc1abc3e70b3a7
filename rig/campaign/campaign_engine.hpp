// The campaign engine (docs/campaign.md): runs a sequence on a rig run by run — check the devices,
// record (rig/campaign/run_recorder.hpp: configure, sync, phases with read-backs, download), store
// the recording with the host log, reconstruct the truth, analyse with every estimator — and
// follows the campaign's failure policy. Every stage is one store transaction (db/store.hpp), so a
// kill at any instant leaves a database whose run statuses are true, and resume() continues at the
// first run that is not complete.
//
// Interruptions (docs/campaign.md, "Failures, interruptions, resume"; modelled on Bluesky's run
// engine): an interrupt request (Ctrl+C once) stops the table with a ramp, closes and downloads the
// recording, marks the run interrupted and pauses the campaign (the run is redone on resume); an
// emergency stop (twice) stops the table at once; `stop` ends the campaign after the current run,
// `abort` interrupts it now and ends it. The table is stopped and the recording closed on every
// exit path.
#pragma once

#include <atomic>
#include <filesystem>
#include <optional>
#include <stdexcept>
#include <string>
#include <vector>

#include "db/store.hpp"
#include "rig/analysis/stored_run.hpp"
#include "rig/analysis/truth_stage.hpp"
#include "rig/campaign/engine_events.hpp"
#include "rig/campaign/engine_subscribers.hpp"
#include "rig/campaign/run_recorder.hpp"
#include "rig/common/version.hpp"
#include "sequences/sequence.hpp"

namespace imurig::campaign {

/// A campaign that cannot start: a device missing or of the wrong kind, a sequence that does not
/// validate. Raised before anything moves; the message names the port, file and line.
class EngineError : public std::runtime_error {
 public:
  using std::runtime_error::runtime_error;
};

/// What an operator asked for, set from a signal handler or another thread (lock-free).
class InterruptRequest {
 public:
  enum Kind : int { kNone = 0, kInterrupt = 1, kEmergencyStop = 2, kStop = 3, kAbort = 4 };
  /// Ctrl+C: the first press interrupts, the second is an emergency stop. Async-signal-safe.
  void press() noexcept {
    const int n = presses_.fetch_add(1) + 1;
    kind_.store(n >= 2 ? kEmergencyStop : kInterrupt);
  }
  void request(Kind kind) noexcept { kind_.store(kind); }
  Kind kind() const noexcept { return static_cast<Kind>(kind_.load()); }
  void clear() noexcept {
    kind_.store(kNone);
    presses_.store(0);
  }

 private:
  std::atomic<int> kind_{kNone};
  std::atomic<int> presses_{0};
};

struct EngineConfig {
  db::RigKind rig_kind = db::RigKind::kSimulation;
  nlohmann::json rig_config = nlohmann::json::object();  // stored with the campaign
  std::optional<std::uint64_t> seed;                     // simulation: ids and runs reproducible
  RecorderOptions recorder;
  analysis::TruthStageOptions truth;  // truth.b0_world_uT: the known field in simulation
  analysis::StoredRunOptions analysis;
  std::string program_version = imurig::program_version();
};

/// Wall time the engine spent per stage (steady clock), for the benchmark and the operator.
struct EngineStageTimes {
  double record_s = 0.0;  // devices: configure, sync, phases, download (simulation included)
  double store_recording_s = 0.0;
  double truth_s = 0.0;
  double analysis_s = 0.0;
};

struct CampaignOutcome {
  db::CampaignId campaign = 0;
  std::string uuid;
  db::CampaignStatus status = db::CampaignStatus::kRunning;
  std::string reason;
  int runs_complete = 0;
  int runs_failed = 0;  // attempts that failed (retried or not)
  int runs_skipped = 0;
  EngineStageTimes times;
};

class CampaignEngine {
 public:
  CampaignEngine(rig::EventLoop& loop, rig::Turntable& table, rig::module::ModuleClient& module,
                 db::Store& store, EngineConfig config);

  void subscribe(EngineSubscriber& subscriber) { subscribers_.push_back(&subscriber); }
  InterruptRequest& interrupts() { return interrupts_; }
  /// Passes an event from outside the engine (a fault injector) to every subscriber, the
  /// store's event table included; the rig time is set here.
  void record(EngineEvent event) { emit(std::move(event)); }

  /// Creates the campaign in the store and runs it. Throws EngineError before anything moves when
  /// a device does not answer as expected.
  CampaignOutcome run(const seq::Campaign& campaign, const std::string& sequence_text,
                      const std::string& sequence_path);

  /// Continues a stored campaign at its first run that is not complete (the sequence is the one
  /// stored with it). A run a crash left running is failed with that reason, then the policy
  /// applies; one left recorded or analysed is finished from its stored data.
  CampaignOutcome resume(db::CampaignId campaign);

 private:
  struct Slot;
  CampaignOutcome run_stored(db::CampaignId id, const seq::Campaign& campaign);
  void check_devices();
  void retry_run_the_policy_stopped_at(const db::CampaignRecord& record);
  // One attempt from pending; returns the run's final status.
  db::RunStatus execute(const db::RunRecord& run, const seq::Campaign& campaign);
  db::RunStatus finish_stages(const db::RunRecord& run, bool had_fault, const std::string& reason);
  void emit(EngineEvent event);
  // A `recovered` event when the module link needed retries or dropped frames during the run:
  // a link fault the client recovered from still leaves a trace (docs/robustness.md).
  void note_link_recovery(const db::RunRecord& run, const rig::module::ClientStats& before);
  EngineEvent event_for(EngineEvent::Kind kind, const db::RunRecord* run) const;

  rig::EventLoop& loop_;
  rig::Turntable& table_;
  rig::module::ModuleClient& module_;
  db::Store& store_;
  EngineConfig config_;
  std::vector<EngineSubscriber*> subscribers_;
  InterruptRequest interrupts_;
  StoreEventLog store_log_;
  db::DeviceIdentity devices_;
  db::CampaignRecord campaign_record_;
  EngineStageTimes times_;
};

/// The sequence's runs as the store's run rows (kind, main rate, revolutions, record length,
/// phases as JSON), with per-run seeds derived from `seed`.
std::vector<db::NewRun> planned_runs(const seq::Campaign& campaign,
                                     std::optional<std::uint64_t> seed);

}  // namespace imurig::campaign
