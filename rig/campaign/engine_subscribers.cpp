#include "rig/campaign/engine_subscribers.hpp"

#include <stdexcept>

#include <fmt/format.h>

#include "sequences/timeline.hpp"

namespace imurig::campaign {

void StoreEventLog::on_event(const EngineEvent& e) {
  const char* kind = nullptr;
  switch (e.kind) {
    case EngineEvent::Kind::kFault:
      kind = "fault";
      break;
    case EngineEvent::Kind::kInterruption:
      kind = "interrupt";
      break;
    case EngineEvent::Kind::kCampaignStart:
      kind = "campaign_start";
      break;
    case EngineEvent::Kind::kCampaignEnd:
      kind = "campaign_end";
      break;
    case EngineEvent::Kind::kInjectedFault:
      kind = "injected_fault";
      break;
    case EngineEvent::Kind::kRecovered:
      kind = "recovered";
      break;
    default:
      return;
  }
  db::NewEvent ev;
  ev.campaign_id = e.campaign_id;
  if (e.run_id != 0) ev.run_id = e.run_id;
  ev.kind = kind;
  ev.reason = e.reason;
  ev.details = e.detail;
  if (!e.status.empty()) ev.details["status"] = e.status;
  ev.rig_time_ns = static_cast<std::int64_t>(e.rig_time_s * 1e9);
  store_.record_event(ev);
}

void ConsoleProgress::on_event(const EngineEvent& e) {
  const std::string who =
      e.run_id != 0 ? fmt::format("run {} {}{}", e.campaign_run_number, e.run_name,
                                  e.attempt > 1 ? fmt::format(" (attempt {})", e.attempt) : "")
                    : std::string();
  const double elapsed = e.rig_time_s - campaign_start_s_;
  const std::string eta =
      campaign_eta_s_ > 0
          ? fmt::format(" | campaign {} left",
                        seq::format_duration(std::max(0.0, campaign_eta_s_ - elapsed)))
          : "";
  if (terminal_ && e.kind != EngineEvent::Kind::kDownload) out_ << "\r\033[K";
  switch (e.kind) {
    case EngineEvent::Kind::kCampaignStart:
      campaign_start_s_ = e.rig_time_s;
      campaign_eta_s_ = e.detail.value("eta_s", 0.0);
      out_ << fmt::format("campaign {} ({}): {} runs, recording time {}\n",
                          e.detail.value("name", ""), e.campaign_uuid.substr(0, 8),
                          e.detail.value("runs", 0), seq::format_duration(campaign_eta_s_));
      break;
    case EngineEvent::Kind::kRunStart:
      out_ << who << ": started\n";
      break;
    case EngineEvent::Kind::kPhase:
      out_ << fmt::format("{}: phase {}/{} {} ({}){}\n", who, e.detail.value("index", 0),
                          e.detail.value("phases", 0), e.detail.value("describe", ""),
                          seq::format_duration(e.detail.value("duration_s", 0.0)), eta);
      break;
    case EngineEvent::Kind::kDownload: {
      const double total = e.detail.value("total", 0.0);
      const double bytes = e.detail.value("bytes", 0.0);
      const bool done = total > 0 && bytes >= total;
      if (!done && e.rig_time_s - last_download_print_s_ < 2.0) break;
      last_download_print_s_ = e.rig_time_s;
      out_ << fmt::format("{}: download {:.0f}/{:.0f} kB at {:.1f} kB/s{}", who, bytes / 1e3,
                          total / 1e3, e.detail.value("rate_bytes_per_s", 0.0) / 1e3,
                          done ? "\n" : (terminal_ ? "\r" : "\n"));
      break;
    }
    case EngineEvent::Kind::kStage:
      out_ << fmt::format("{}: {} stored\n", who, e.detail.value("stage", ""));
      break;
    case EngineEvent::Kind::kFault:
      out_ << fmt::format("{}: FAULT {}\n", who, e.reason);
      break;
    case EngineEvent::Kind::kInterruption:
      out_ << fmt::format("{}: INTERRUPTED {}\n", who, e.reason);
      break;
    case EngineEvent::Kind::kInjectedFault:
      out_ << fmt::format("{}: injected fault: {}\n", who, e.reason);
      break;
    case EngineEvent::Kind::kRecovered:
      out_ << fmt::format("{}: recovered: {}\n", who, e.reason);
      break;
    case EngineEvent::Kind::kRunEnd:
      out_ << fmt::format("{}: {}{}\n", who, e.status, e.reason.empty() ? "" : " — " + e.reason);
      break;
    case EngineEvent::Kind::kCampaignEnd:
      out_ << fmt::format("campaign {}: {}{}\n", e.campaign_uuid.substr(0, 8), e.status,
                          e.reason.empty() ? "" : " — " + e.reason);
      break;
    case EngineEvent::Kind::kSamples:
      // A countdown on a terminal only; a log gets the phase lines.
      if (terminal_) {
        out_ << fmt::format("{}: {:.0f}° | phase {} left{}", who, e.detail.value("angle_deg", 0.0),
                            seq::format_duration(e.detail.value("phase_left_s", 0.0)), eta);
      }
      break;
  }
  out_.flush();
}

JsonLinesLog::JsonLinesLog(const std::filesystem::path& path) : out_(path, std::ios::app) {
  if (!out_) throw std::runtime_error("cannot open the log " + path.string() + " for appending");
}

void JsonLinesLog::on_event(const EngineEvent& e) {
  out_ << to_json(e).dump() << '\n';
  out_.flush();
}

}  // namespace imurig::campaign
