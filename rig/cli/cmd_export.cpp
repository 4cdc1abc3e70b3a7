// `rig export run|campaign|noise`: stored results as plain files for other tools
// (rig/exchange/*.hpp, docs/exchange.md):
//   rig export run RUN --db FILE --out DIR [--force]
//   rig export campaign CAMPAIGN --db FILE --out DIR [--force]
//   rig export noise RUN --db FILE --kalibr imu.yaml [--json noise.json] [--rostopic /imu0]
// RUN is a run number, a run uuid prefix (≥ 4 characters) or `last`; CAMPAIGN an id, a name, a
// uuid prefix or `last`. A non-empty output directory is refused unless --force.
#include <filesystem>
#include <iostream>
#include <memory>
#include <stdexcept>
#include <string>

#include "db/store.hpp"
#include "rig/analysis/stored_run.hpp"
#include "rig/cli/commands.hpp"
#include "rig/cli/query_options.hpp"
#include "rig/common/log.hpp"
#include "rig/exchange/campaign_export.hpp"
#include "rig/exchange/export_files.hpp"
#include "rig/exchange/noise_export.hpp"
#include "rig/exchange/run_export.hpp"
#include "rig/io/noise_model_io.hpp"
#include "rig/io/owned_dir.hpp"

namespace imurig::cli {
namespace {

struct ExportOptions {
  std::string target;  // RUN or CAMPAIGN
  std::string db = "rig.db";
  std::string out;
  bool force = false;
  bool recompute_estimates = false;
  std::string kalibr;
  std::string json;
  std::string rostopic = "/imu0";
};

void require_db(const std::string& path) {
  if (!std::filesystem::exists(path))
    throw std::runtime_error("--db " + path + ": no such database");
}

void run_export_run(const ExportOptions& o) {
  require_db(o.db);
  db::Store store = open_results_database(o.db);  // read-only
  const db::RunRecord run = analysis::resolve_run(store, o.target);
  exchange::prepare_output_dir(o.out, o.force);
  exchange::RunExportOptions options;
  options.recompute_estimates = o.recompute_estimates;
  const exchange::RunExport e = exchange::export_run(store, run, o.out, options);
  std::cout << analysis::describe_run(run) << ": " << e.files.size() << " files in " << o.out
            << "\n";
  for (const exchange::ExportedFile& f : e.files) {
    std::cout << "  " << f.name << "  " << f.bytes << " B"
              << (f.rows ? "  " + std::to_string(*f.rows) + " rows" : "") << "\n";
  }
}

void run_export_campaign(const ExportOptions& o) {
  require_db(o.db);
  db::Store store = open_results_database(o.db);  // read-only
  const db::CampaignRecord c = exchange::resolve_campaign(store, o.target);
  exchange::prepare_output_dir(o.out, o.force);
  const nlohmann::json manifest = exchange::export_campaign(store, c, o.out);
  std::cout << "campaign " << c.id << " (" << c.name << ", " << c.uuid.substr(0, 8)
            << "): " << manifest.at("runs").size() << " run attempts in " << o.out
            << " (manifest.json)\n";
}

void run_export_noise(const ExportOptions& o) {
  require_db(o.db);
  if (o.kalibr.empty() && o.json.empty() && o.out.empty()) {
    throw UsageError(
        "export noise: give --out DIR (imu.yaml and noise.json), --kalibr FILE or --noise-json "
        "FILE");
  }
  db::Store store = open_results_database(o.db);  // read-only
  const db::RunRecord run = analysis::resolve_run(store, o.target);
  const est::NoiseModel model = exchange::stored_noise_model(store, run);
  if (!o.out.empty()) {
    // The same two files, with the same names, as `rig allan --out`.
    io::claim_output_dir(o.out, "--out");
    const std::filesystem::path dir(o.out);
    io::write_kalibr_yaml((dir / "imu.yaml").string(), model, o.rostopic);
    io::write_noise_json((dir / "noise.json").string(), model);
    std::cout << analysis::describe_run(run) << ": imu.yaml and noise.json in " << o.out << "\n";
  }
  if (!o.kalibr.empty()) {
    io::write_kalibr_yaml(o.kalibr, model, o.rostopic);
    std::cout << analysis::describe_run(run) << ": Kalibr noise YAML " << o.kalibr << "\n";
  }
  if (!o.json.empty()) {
    io::write_noise_json(o.json, model);
    std::cout << analysis::describe_run(run) << ": noise model JSON " << o.json << "\n";
  }
}

void add_export_command(CLI::App& app) {
  CLI::App* cmd = app.add_subcommand("export", "Export runs, campaigns and noise models as files");
  cmd->require_subcommand(1);

  auto run = std::make_shared<ExportOptions>();
  CLI::App* r =
      cmd->add_subcommand("run", "A run's samples, truth, estimates, metrics and metadata");
  r->add_option("RUN", run->target, "Run number, run uuid prefix (>= 4 characters) or 'last'")
      ->required();
  r->add_option("--db", run->db, "Results database")->capture_default_str();
  r->add_option("--out", run->out, "Output directory (created; must be empty)")->required();
  r->add_flag(
      "--force", run->force,
      "Write into a non-empty directory (an earlier export's files replaced, nothing else)");
  r->add_flag("--recompute-estimates", run->recompute_estimates,
              "Re-run every estimator (default options) and write its per-sample estimates");
  r->callback([run] { run_export_run(*run); });

  auto camp = std::make_shared<ExportOptions>();
  CLI::App* c =
      cmd->add_subcommand("campaign", "A campaign: manifest.json, runs.csv, a directory per run");
  c->add_option("CAMPAIGN", camp->target, "Campaign id, name, uuid prefix or 'last'")->required();
  c->add_option("--db", camp->db, "Results database")->capture_default_str();
  c->add_option("--out", camp->out, "Output directory (created; must be empty)")->required();
  c->add_flag(
      "--force", camp->force,
      "Write into a non-empty directory (an earlier export's files replaced, nothing else)");
  c->callback([camp] { run_export_campaign(*camp); });

  auto noise = std::make_shared<ExportOptions>();
  CLI::App* n = cmd->add_subcommand("noise", "A static run's noise model as Kalibr YAML / JSON");
  n->add_option("RUN", noise->target, "Run number, run uuid prefix (>= 4 characters) or 'last'")
      ->required();
  n->add_option("--db", noise->db, "Results database")->capture_default_str();
  n->add_option("--kalibr", noise->kalibr, "Kalibr IMU noise YAML to write");
  n->add_option("--out", noise->out, "Directory for imu.yaml (Kalibr) and noise.json");
  n->add_option("--noise-json", noise->json, "Project noise-model JSON to write");
  // The old name of --noise-json: --json is a format flag elsewhere (docs/cli.md).
  n->add_option_function<std::string>(
       "--json",
       [noise](const std::string& file) {
         log::warn("export noise --json is deprecated: use --noise-json {}", file);
         noise->json = file;
       },
       "Deprecated name of --noise-json")
      ->group("");
  n->add_option("--rostopic", noise->rostopic, "rostopic written into the Kalibr YAML")
      ->capture_default_str();
  n->callback([noise] { run_export_noise(*noise); });
}

const CommandRegistration kExportRegistration{96, add_export_command};

}  // namespace
}  // namespace imurig::cli
