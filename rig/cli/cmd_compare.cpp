// `rig compare`: estimators side by side over the runs a filter selects (ours: estimator × rate;
// --layout paper: the paper's Table 5), one metric across campaigns / firmware / modules
// (--across), and limit checks with PASS / MARGINAL / FAIL (--limits FILE). Read-only.
//
// Exit status with --limits: 0 when every check passes or is marginal, 1 when any fails (so a
// script can gate on it), 2 for an error.
#include <iostream>
#include <memory>
#include <string>

#include "rig/cli/commands.hpp"
#include "rig/cli/query_options.hpp"
#include "rig/results/compare.hpp"
#include "rig/results/limits.hpp"

namespace imurig::cli {
namespace {

struct CompareOptions {
  FilterOptions filter;
  std::string campaign_arg;  // positional CAMPAIGN (same as --campaign)
  std::string metric = "total_error_rmse_deg";
  std::string layout = "ours";
  std::string across;
  std::string limits;
  bool details = false;
  std::string format = "table";
};

void run_compare(const CompareOptions& o) {
  FilterOptions f = o.filter;
  if (!o.campaign_arg.empty()) {
    if (!f.campaign.empty() && f.campaign != o.campaign_arg) {
      throw UsageError("give the campaign once: CAMPAIGN '" + o.campaign_arg +
                       "' and --campaign '" + f.campaign + "' differ");
    }
    f.campaign = o.campaign_arg;
  }
  const results::RunFilter filter = f.to_filter();
  const io::OutputFormat format = io::parse_output_format(o.format);
  db::Store store = open_results_database(f.db);

  if (!o.limits.empty()) {
    const std::vector<results::Limit> limits = results::read_limits(o.limits);
    const results::LimitReport report = results::check_limits(store, filter, limits, o.limits);
    (o.details ? report.checks_table() : report.runs_table()).write(std::cout, format);
    std::cerr << "limits " << o.limits << ": " << report.checks.size() << " checks, " << report.pass
              << " PASS, " << report.marginal << " MARGINAL, " << report.fail
              << " FAIL: " << results::to_string(report.overall()) << "\n";
    if (report.checks.empty()) std::cerr << "no analysis matched the filter and the limits\n";
    if (report.overall() == results::Verdict::kFail) throw CommandExit(kExitCheckFailed);
    return;
  }
  if (!o.across.empty()) {
    results::metric_across(results::fetch_metric(store, filter, o.metric),
                           results::parse_group_by(o.across))
        .write(std::cout, format);
    return;
  }
  if (o.layout == "paper") {
    const std::string init = filter.init_mode.value_or("paper");
    results::paper_table5(store, filter, init).write(std::cout, format);
    return;
  }
  if (format == io::OutputFormat::kTable) std::cout << o.metric << " (mean over runs)\n";
  results::estimators_by_rate(results::fetch_metric(store, filter, o.metric))
      .write(std::cout, format);
}

}  // namespace

void add_compare_command(CLI::App& app) {
  auto o = std::make_shared<CompareOptions>();
  CLI::App* cmd = app.add_subcommand(
      "compare",
      "Estimators over runs (ours or the paper's Table 5), a metric across campaigns or "
      "firmware, limits with PASS/MARGINAL/FAIL");
  cmd->add_option("CAMPAIGN", o->campaign_arg, "Campaign name, #id or uuid prefix (optional)");
  add_filter_options(*cmd, o->filter);
  add_format_option(*cmd, o->format);
  cmd->add_option("--metric", o->metric, "Metric to compare (rig query metrics lists them)")
      ->capture_default_str();
  cmd->add_option("--layout", o->layout,
                  "ours: estimator x rate; paper: Table 5 (runs x "
                  "estimators, quaternion and bias RMSE)")
      ->check(CLI::IsMember({"ours", "paper"}))
      ->capture_default_str();
  cmd->add_option("--across", o->across,
                  "Group the metric by campaign, firmware, module, sensor-firmware or none "
                  "(n, mean, sd, min, max per estimator and rate)");
  cmd->add_option("--limits", o->limits, "Limits file (TOML [[limit]] tables; docs/results.md)");
  cmd->add_flag("--details", o->details, "With --limits: one row per check instead of per run");
  cmd->callback([o] { run_compare(*o); });
}

namespace {
const CommandRegistration kCompareRegistration{89, add_compare_command};
}  // namespace

}  // namespace imurig::cli
