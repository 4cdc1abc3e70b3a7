#include "rig/campaign/engine_events.hpp"

namespace imurig::campaign {

std::string_view to_string(EngineEvent::Kind kind) {
  switch (kind) {
    case EngineEvent::Kind::kCampaignStart:
      return "campaign_start";
    case EngineEvent::Kind::kRunStart:
      return "run_start";
    case EngineEvent::Kind::kPhase:
      return "phase";
    case EngineEvent::Kind::kSamples:
      return "samples";
    case EngineEvent::Kind::kDownload:
      return "download";
    case EngineEvent::Kind::kStage:
      return "stage";
    case EngineEvent::Kind::kFault:
      return "fault";
    case EngineEvent::Kind::kInterruption:
      return "interruption";
    case EngineEvent::Kind::kRunEnd:
      return "run_end";
    case EngineEvent::Kind::kCampaignEnd:
      return "campaign_end";
    case EngineEvent::Kind::kInjectedFault:
      return "injected_fault";
    case EngineEvent::Kind::kRecovered:
      return "recovered";
  }
  return "?";
}

nlohmann::json to_json(const EngineEvent& e) {
  nlohmann::json j{
      {"event", to_string(e.kind)}, {"t", e.rig_time_s}, {"campaign", e.campaign_uuid}};
  if (e.run_id != 0) {
    j["run_id"] = e.run_id;
    j["run"] = e.campaign_run_number;
    j["attempt"] = e.attempt;
    j["name"] = e.run_name;
  }
  if (!e.status.empty()) j["status"] = e.status;
  if (!e.reason.empty()) j["reason"] = e.reason;
  if (!e.detail.empty()) j["detail"] = e.detail;
  return j;
}

}  // namespace imurig::campaign
