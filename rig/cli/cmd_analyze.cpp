// `rig analyze RUN...`: re-runs the analysis pipeline (rig/analysis/pipeline.hpp) on stored runs
// from their raw recordings and stores a new analysis per estimator × init mode beside the old
// ones; prints the metrics. RUN is a global run number, a run uuid prefix (≥ 4 characters) or
// `last`. Static runs get their noise models (Allan analysis) instead.
#include <filesystem>
#include <iostream>
#include <memory>
#include <string>
#include <vector>

#include "db/store.hpp"
#include "estimators/registry.hpp"
#include "rig/analysis/recording_quality.hpp"
#include "rig/analysis/run_estimators.hpp"
#include "rig/analysis/stored_run.hpp"
#include "rig/cli/commands.hpp"
#include "rig/cli/option_checks.hpp"
#include "rig/exchange/run_import.hpp"
#include "rig/io/result_table.hpp"

namespace imurig::cli {
namespace {

struct AnalyzeOptions {
  std::vector<std::string> runs;
  std::string db = "rig.db";
  std::vector<std::string> estimators;
  std::string init;  // empty: both
  std::vector<std::string> params;
  std::string format = "table";
  bool store_estimates = false;
  unsigned threads = 0;
};

io::ResultTable metrics_table() {
  return io::ResultTable({{"run"},
                          {"analysis"},
                          {"estimator"},
                          {"init"},
                          {"q_rmse_w", 4},
                          {"q_rmse_x", 4},
                          {"q_rmse_y", 4},
                          {"q_rmse_z", 4},
                          {"total_rmse_deg", 2},
                          {"heading_rmse_deg", 2},
                          {"inclination_rmse_deg", 2},
                          {"total_late_rmse_deg", 2}});
}

// An imported run has no engine to finish it: once analysed it is complete, as after
// `rig import --analyze` (a run a kill left `recorded` would otherwise stay `analysed`).
void complete_imported_run(db::Store& store, db::RunId id) {
  const std::optional<db::RunRecord> run = store.run(id);
  if (!run || run->status != db::RunStatus::kAnalysed) return;
  const std::optional<db::CampaignRecord> campaign = store.campaign(run->campaign_id);
  if (!campaign || campaign->rig_kind != db::RigKind::kImport) return;
  store.mark_run_complete(id);
  exchange::settle_import_campaign(store, campaign->id);
}

void run_analyze(const AnalyzeOptions& o) {
  const io::OutputFormat format = io::parse_output_format(o.format);
  if (!std::filesystem::exists(o.db)) {
    throw std::runtime_error("--db " + o.db + ": no such database");
  }
  analysis::StoredRunOptions options;
  options.store_estimates = o.store_estimates;
  options.pipeline.threads = o.threads;
  for (const std::string& name : o.estimators) {
    if (!est::is_estimator_name(name)) est::make_estimator(name);  // throws naming the known set
    options.pipeline.estimators.push_back(name);
  }
  if (!o.init.empty()) options.pipeline.init_modes = {analysis::parse_init_mode(o.init)};
  for (const std::string& p : o.params) {
    const std::size_t eq = p.find('=');
    if (eq == std::string::npos || eq == 0) {
      throw UsageError("--param '" + p + "': expected key=value");
    }
    options.pipeline.overrides.emplace_back(p.substr(0, eq), p.substr(eq + 1));
  }

  db::Store store(o.db);
  // Every RUN is resolved before anything is analysed, so a typo stores nothing.
  std::vector<db::RunRecord> runs;
  for (const std::string& spec : o.runs) runs.push_back(analysis::resolve_run(store, spec));

  io::ResultTable table = metrics_table();
  for (const db::RunRecord& run : runs) {
    const analysis::StoredAnalysis a = analysis::analyse_stored_run(store, run.id, options);
    complete_imported_run(store, run.id);
    if (a.is_static) {
      std::cerr << analysis::describe_run(run) << ": static run, " << a.noise_models.size()
                << " noise models stored (Allan analysis)\n";
      continue;
    }
    const analysis::CalibrationResult& c = a.result.calibration;
    for (const std::string& w : analysis::recording_quality_warnings(c.plausibility, c.timing)) {
      std::cerr << "warning: " << analysis::describe_run(run) << ": " << w << "\n";
    }
    std::cerr << analysis::describe_run(run) << ": " << a.analyses.size()
              << " analyses stored; rest window " << c.rest_window_s << " s, b0 from "
              << analysis::to_string(c.b0_source) << ", hard iron "
              << (c.hard_iron.applied ? "removed" : "not removed: " + c.hard_iron.reason) << "; "
              << a.times.total_s() << " s\n";
    for (std::size_t i = 0; i < a.analyses.size(); ++i) {
      const analysis::EstimatorAnalysis& e = a.result.analyses[i];
      const est::RunMetrics& m = e.metrics;
      table.add_row({run.run_number, a.analyses[i], e.estimator,
                     std::string(analysis::to_string(e.init)),
                     io::number_or_missing(m.quat_component_rmse_wxyz[0]),
                     io::number_or_missing(m.quat_component_rmse_wxyz[1]),
                     io::number_or_missing(m.quat_component_rmse_wxyz[2]),
                     io::number_or_missing(m.quat_component_rmse_wxyz[3]),
                     io::number_or_missing(m.total_error_rmse_deg),
                     io::number_or_missing(m.heading_error_rmse_deg),
                     io::number_or_missing(m.inclination_error_rmse_deg),
                     io::number_or_missing(m.total_error_late_rmse_deg)});
    }
  }
  if (!table.rows().empty()) table.write(std::cout, format);
}

}  // namespace

void add_analyze_command(CLI::App& app) {
  auto options = std::make_shared<AnalyzeOptions>();
  CLI::App* cmd = app.add_subcommand(
      "analyze", "Re-run the analysis of stored runs from their raw recordings (new analyses)");
  cmd->add_option("RUN", options->runs, "Run number, run uuid prefix (>= 4 characters) or 'last'")
      ->required();
  cmd->add_option("--db", options->db, "Results database")->capture_default_str();
  cmd->add_option("--estimator", options->estimators,
                  "Only this estimator (repeatable; default: every one)");
  cmd->add_option("--init", options->init, "Only this init mode (default: both)")
      ->check(CLI::IsMember({"paper", "aligned"}));
  cmd->add_option("--param", options->params,
                  "Parameter override key=value or estimator.key=value (repeatable)");
  add_format_option(cmd, options->format, "Output format");
  cmd->add_flag("--store-estimates", options->store_estimates,
                "Also store every analysis's per-sample estimates (64 B per sample)");
  cmd->add_option("--threads", options->threads, "Estimator threads (0: one per core)")
      ->check(count_in(0, 1024))
      ->capture_default_str();
  cmd->callback([options] { run_analyze(*options); });
}

namespace {
const CommandRegistration kAnalyzeRegistration{75, add_analyze_command};
}  // namespace

}  // namespace imurig::cli
