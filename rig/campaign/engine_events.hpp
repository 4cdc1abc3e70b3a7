// Typed records the campaign engine emits (docs/campaign.md, "Records"), in the spirit of Bluesky's
// documents and OpenHTF's test records: every subscriber — the console progress display, the
// JSON-lines log, the store's event table — sees the same stream.
#pragma once

#include <cstdint>
#include <string>
#include <string_view>

#include <nlohmann/json.hpp>

namespace imurig::campaign {

struct EngineEvent {
  enum class Kind {
    kCampaignStart,  // detail: runs, eta_s
    kRunStart,       // run, attempt
    kPhase,          // phase index, its description, duration_s
    kSamples,        // read-backs so far (detail), during a phase
    kDownload,       // bytes, total, rate
    kStage,          // a stored stage: recording, truth, analysis
    kFault,          // reason, detail: stage, kind
    kInterruption,   // reason, detail: kind (interrupt, emergency_stop, stop, abort)
    kRunEnd,         // status, reason
    kCampaignEnd,    // status, reason
    kInjectedFault,  // a simulated fault fired (--faults): reason, detail: fault, run
    kRecovered,      // a link fault the drivers recovered from: reason, detail: retries, ...
  };
  Kind kind = Kind::kRunStart;
  double rig_time_s = 0.0;  // rig clock (virtual in simulation)
  std::string campaign_uuid;
  std::int64_t campaign_id = 0;
  std::int64_t run_id = 0;               // 0: campaign-level
  std::int64_t campaign_run_number = 0;  // position in the sequence, 1-based
  int attempt = 0;
  std::string run_name;
  std::string status;  // run or campaign status at kRunEnd / kCampaignEnd
  std::string reason;
  nlohmann::json detail = nlohmann::json::object();
};

std::string_view to_string(EngineEvent::Kind kind);

/// One JSON object (a JSON-lines record): {"event": "run_start", "t": ..., ...}.
nlohmann::json to_json(const EngineEvent& event);

class EngineSubscriber {
 public:
  virtual ~EngineSubscriber() = default;
  virtual void on_event(const EngineEvent& event) = 0;
};

}  // namespace imurig::campaign
