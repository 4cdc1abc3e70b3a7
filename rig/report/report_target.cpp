#include "rig/report/report_target.hpp"

#include <cctype>
#include <optional>
#include <stdexcept>
#include <string>
#include <vector>

#include "rig/analysis/stored_run.hpp"

namespace imurig::report {
namespace {

std::string describe_campaign(const db::CampaignRecord& c) {
  return "campaign " + std::to_string(c.id) + " (" + c.name + ", " + c.uuid.substr(0, 8) + ")";
}

bool hex_like(std::string_view s) {
  return s.size() >= 4 && s.find_first_not_of("0123456789abcdefABCDEF-") == std::string_view::npos;
}

}  // namespace

std::optional<db::CampaignRecord> find_campaign(db::Store& store, std::string_view spec,
                                                bool by_id) {
  if (by_id) {
    return store.campaign(std::stoll(std::string(spec)));
  }
  std::vector<db::CampaignRecord> matches;
  if (hex_like(spec)) {
    std::string prefix(spec);
    for (char& ch : prefix) ch = static_cast<char>(std::tolower(static_cast<unsigned char>(ch)));
    try {
      if (auto c = store.campaign_by_uuid_prefix(prefix)) matches.push_back(*c);
    } catch (const db::StoreError& e) {
      throw std::runtime_error("campaign '" + std::string(spec) + "': " + e.what());
    }
  }
  for (db::CampaignRecord& c : store.campaigns()) {
    if (c.name == spec && (matches.empty() || matches.front().id != c.id)) {
      matches.push_back(std::move(c));
    }
  }
  if (matches.empty()) return std::nullopt;
  if (matches.size() > 1) {
    std::string list;
    for (const db::CampaignRecord& c : matches) list += "\n  " + describe_campaign(c);
    throw std::runtime_error("campaign '" + std::string(spec) +
                             "' is ambiguous; use campaign:<id> with one of:" + list);
  }
  return matches.front();
}

ReportTarget resolve_report_target(db::Store& store, std::string_view spec) {
  constexpr std::string_view kPrefix = "campaign:";
  if (spec.substr(0, kPrefix.size()) == kPrefix) {
    const std::string_view rest = spec.substr(kPrefix.size());
    const bool by_id = !rest.empty() && rest.size() <= 18 &&
                       rest.find_first_not_of("0123456789") == std::string_view::npos;
    std::optional<db::CampaignRecord> c;
    if (by_id) {
      c = find_campaign(store, rest, true);
    }
    if (!c && !rest.empty()) c = find_campaign(store, rest, false);
    if (!c)
      throw std::runtime_error("'" + std::string(spec) +
                               "': no campaign with that id, uuid prefix or name");
    return *c;
  }
  std::optional<db::RunRecord> run;
  std::string run_error;
  try {
    run = analysis::resolve_run(store, spec);
  } catch (const std::exception& e) {
    run_error = e.what();
  }
  std::optional<db::CampaignRecord> campaign;
  if (spec != "last") campaign = find_campaign(store, spec, false);
  if (run && campaign) {
    throw std::runtime_error("'" + std::string(spec) + "' names both " +
                             analysis::describe_run(*run) + " and " + describe_campaign(*campaign) +
                             "; write campaign:" + std::to_string(campaign->id) +
                             " for the campaign or a longer uuid prefix");
  }
  if (run) return *run;
  // An ambiguous run prefix that is also a campaign's is not settled by guessing the campaign.
  if (campaign && run_error.find("ambiguous") != std::string::npos) {
    throw std::runtime_error(run_error + "; it also names " + describe_campaign(*campaign) +
                             " (write campaign:" + std::to_string(campaign->id) + ")");
  }
  if (campaign) return *campaign;
  throw std::runtime_error(run_error + "; no campaign has that uuid prefix or name either");
}

}  // namespace imurig::report
