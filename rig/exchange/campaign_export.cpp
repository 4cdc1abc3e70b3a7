#include "rig/exchange/campaign_export.hpp"

#include <stdexcept>
#include <string>
#include <vector>

#include "db/sha256.hpp"
#include "rig/exchange/export_files.hpp"
#include "rig/exchange/run_export.hpp"
#include "rig/io/float_format.hpp"
#include "rig/io/result_table.hpp"

namespace imurig::exchange {
namespace {

using io::csv_field;

std::string run_dir_name(const db::RunRecord& r) {
  return "run-" + std::to_string(r.campaign_run_number) + "-a" + std::to_string(r.attempt);
}

}  // namespace

db::CampaignRecord resolve_campaign(db::Store& store, const std::string& spec) {
  const std::vector<db::CampaignRecord> all = store.campaigns();  // newest first
  if (spec == "last") {
    if (all.empty()) throw std::runtime_error("campaign 'last': the database has no campaigns");
    return all.front();
  }
  if (!spec.empty() && spec.size() <= 18 &&
      spec.find_first_not_of("0123456789") == std::string::npos) {
    if (auto c = store.campaign(std::stoll(spec))) return *c;
  }
  for (const db::CampaignRecord& c : all) {
    if (c.name == spec) return c;
  }
  if (spec.size() >= 4 && spec.find_first_not_of("0123456789abcdef-") == std::string::npos) {
    if (auto c = store.campaign_by_uuid_prefix(spec)) return *c;
  }
  throw std::runtime_error("campaign '" + spec +
                           "': no campaign with that id, name or uuid prefix");
}

nlohmann::json export_campaign(db::Store& store, const db::CampaignRecord& c,
                               const std::filesystem::path& dir) {
  nlohmann::json manifest = {{"format", "imurig-campaign-export"},
                             {"version", kCampaignExportVersion}};
  manifest["campaign"] = {
      {"id", c.id},
      {"uuid", c.uuid},
      {"name", c.name},
      {"operator", c.operator_name},
      {"notes", c.notes},
      {"rig_kind", std::string(db::to_string(c.rig_kind))},
      {"sequence_path", c.sequence_path},
      {"sequence_sha256", c.sequence_sha256},
      {"failure_policy", c.failure_policy},
      {"rig_config", c.rig_config},
      {"seed", c.seed ? nlohmann::json(*c.seed) : nlohmann::json(nullptr)},
      {"program_version", c.program_version},
      {"status", std::string(db::to_string(c.status))},
      {"status_reason", c.status_reason},
      {"created_at", c.created_at},
      {"ended_at", c.ended_at ? nlohmann::json(*c.ended_at) : nlohmann::json(nullptr)}};
  std::vector<ExportedFile> top;
  top.push_back(write_export_file(dir, "sequence.toml", c.sequence_text, false));
  manifest["sequence"] = {{"file", "sequence.toml"}, {"sha256", top.back().sha256}};

  std::string runs_csv =
      "run_number,uuid,campaign_run_number,attempt,name,kind,rate_dps,status,exit_reason,"
      "analyses,has_truth,directory\n";
  nlohmann::json runs = nlohmann::json::array();
  for (const db::RunRecord& r : store.runs_of_campaign(c.id)) {
    const std::string sub = run_dir_name(r);
    const RunExport e = export_run(store, r, dir / sub);
    nlohmann::json files = nlohmann::json::array();
    for (const ExportedFile& f : e.files) {
      ExportedFile g = f;
      g.name = sub + "/" + f.name;
      files.push_back(to_json(g));
    }
    runs.push_back({{"directory", sub},
                    {"run_number", r.run_number},
                    {"uuid", r.uuid},
                    {"campaign_run_number", r.campaign_run_number},
                    {"attempt", r.attempt},
                    {"name", r.name},
                    {"kind", std::string(db::to_string(r.kind))},
                    {"rate_dps", r.rate_dps},
                    {"status", std::string(db::to_string(r.status))},
                    {"files", files}});
    runs_csv += std::to_string(r.run_number) + ',' + r.uuid + ',' +
                std::to_string(r.campaign_run_number) + ',' + std::to_string(r.attempt) + ',' +
                csv_field(r.name) + ',' + std::string(db::to_string(r.kind)) + ',';
    io::append_shortest(runs_csv, r.rate_dps);
    runs_csv += ',' + std::string(db::to_string(r.status)) + ',' + csv_field(r.exit_reason) + ',' +
                std::to_string(e.run_json.at("analyses").size()) + ',' +
                (e.run_json.at("truth").is_null() ? "0" : "1") + ',' + sub + '\n';
  }
  top.push_back(write_export_file(dir, "runs.csv", runs_csv, true));
  manifest["runs"] = runs;
  nlohmann::json files = nlohmann::json::array();
  for (const ExportedFile& f : top) files.push_back(to_json(f));
  manifest["files"] = files;
  write_export_file(dir, "manifest.json", manifest.dump(2) + "\n", false);
  return manifest;
}

}  // namespace imurig::exchange
