#include "rig/campaign/sim_faults.hpp"

#include <charconv>
#include <stdexcept>

namespace imurig::campaign {

using namespace std::chrono_literals;

std::vector<SimFault> parse_sim_faults(std::string_view text) {
  std::vector<SimFault> out;
  while (!text.empty()) {
    const auto comma = text.find(',');
    const std::string_view item = text.substr(0, comma);
    text = comma == std::string_view::npos ? std::string_view() : text.substr(comma + 1);
    const auto colon = item.find(':');
    const std::string_view kind = item.substr(0, colon);
    SimFault f;
    if (kind == "stall") {
      f.kind = SimFault::Kind::kStall;
    } else if (kind == "link-loss") {
      f.kind = SimFault::Kind::kLinkLoss;
    } else if (kind == "module-reset") {
      f.kind = SimFault::Kind::kModuleReset;
    } else if (kind == "disconnect") {
      f.kind = SimFault::Kind::kDisconnect;
    } else {
      throw std::invalid_argument("--faults: unknown fault '" + std::string(item) +
                                  "' (known: stall:N, link-loss:N, module-reset:N, disconnect:N)");
    }
    const std::string_view number =
        colon == std::string_view::npos ? std::string_view() : item.substr(colon + 1);
    const auto [p, ec] = std::from_chars(number.data(), number.data() + number.size(), f.run);
    if (ec != std::errc() || p != number.data() + number.size() || f.run < 1) {
      throw std::invalid_argument("--faults: '" + std::string(item) +
                                  "' needs a run number, e.g. stall:3");
    }
    out.push_back(f);
  }
  return out;
}

std::string_view to_string(SimFault::Kind kind) {
  switch (kind) {
    case SimFault::Kind::kStall:
      return "stall";
    case SimFault::Kind::kLinkLoss:
      return "link-loss";
    case SimFault::Kind::kModuleReset:
      return "module-reset";
    case SimFault::Kind::kDisconnect:
      return "disconnect";
  }
  return "?";
}

void SimFaultInjector::note_injected(const EngineEvent& trigger, const SimFault& fault) {
  ++injected_;
  if (!recorder_) return;
  EngineEvent e = trigger;
  e.kind = EngineEvent::Kind::kInjectedFault;
  e.status.clear();
  e.reason = "simulated " + std::string(to_string(fault.kind)) + " (--faults " +
             std::string(to_string(fault.kind)) + ":" + std::to_string(fault.run) + ")";
  e.detail = {{"fault", std::string(to_string(fault.kind))}, {"run", fault.run}};
  recorder_(std::move(e));
}

SimFaultInjector::SimFaultInjector(rig::EventLoop& loop, sim::SimRig& rig,
                                   std::vector<SimFault> faults)
    : loop_(loop),
      rig_(rig),
      faults_(std::move(faults)),
      done_(faults_.size(), false),
      timer_(loop) {}

void SimFaultInjector::on_event(const EngineEvent& e) {
  if (e.attempt != 1) return;
  for (std::size_t i = 0; i < faults_.size(); ++i) {
    const SimFault& f = faults_[i];
    if (done_[i] || f.run != e.campaign_run_number) continue;
    const bool rotation_phase = e.kind == EngineEvent::Kind::kPhase &&
                                e.detail.value("describe", std::string()).rfind("rotate", 0) == 0;
    const bool download = e.kind == EngineEvent::Kind::kDownload;
    auto later = [this, trigger = e, f](auto action) {
      timer_.expires_after(5s);
      timer_.async_wait([this, action, trigger, f](const boost::system::error_code& ec) {
        if (ec) return;
        action();
        note_injected(trigger, f);
      });
    };
    switch (f.kind) {
      case SimFault::Kind::kStall:
        if (!rotation_phase) continue;
        later([this] { rig_.stage_sim().stall_now(); });
        break;
      case SimFault::Kind::kModuleReset:
        if (!rotation_phase) continue;
        later([this] { rig_.module_sim().power_cycle(1s); });
        break;
      case SimFault::Kind::kDisconnect:
        if (!rotation_phase) continue;
        later([this] { rig_.module_pipe().lose_link(3s, rig::LinkLossKind::kDisconnect); });
        break;
      case SimFault::Kind::kLinkLoss:
        if (!download) continue;
        rig_.module_pipe().lose_link(2s, rig::LinkLossKind::kSilent);
        note_injected(e, f);
        break;
    }
    done_[i] = true;
    ++fired_;
  }
}

}  // namespace imurig::campaign
