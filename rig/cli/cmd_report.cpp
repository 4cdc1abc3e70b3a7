// `rig report RUN|CAMPAIGN --db FILE --out DIR`: an HTML report (DIR/index.html, self-contained,
// opens from the file system) with the tables and the paper's figures of a run or a campaign,
// every figure as PNG and SVG with its data and gnuplot script (rig/report/*, docs/report.md).
// RUN: run number, run uuid prefix (>= 4 characters) or `last`; CAMPAIGN: campaign:<id>,
// campaign:<uuid prefix or name>, or a bare campaign uuid prefix or name when no run matches.
#include <chrono>
#include <filesystem>
#include <iostream>
#include <memory>
#include <string>
#include <variant>
#include <vector>

#include "db/store.hpp"
#include "estimators/registry.hpp"
#include "rig/analysis/stored_run.hpp"
#include "rig/cli/commands.hpp"
#include "rig/cli/option_checks.hpp"
#include "rig/cli/query_options.hpp"
#include "rig/common/log.hpp"
#include "rig/io/owned_dir.hpp"
#include "rig/report/campaign_report.hpp"
#include "rig/report/report_target.hpp"
#include "rig/report/run_report.hpp"

namespace imurig::cli {
namespace {

struct ReportCliOptions {
  std::string target;
  std::string db = "rig.db";
  std::string out;
  std::string format = "svg";
  std::vector<std::string> estimators;
  unsigned threads = 0;
};

void run_report(const ReportCliOptions& o) {
  const auto start = std::chrono::steady_clock::now();
  if (!std::filesystem::exists(o.db)) {
    throw std::runtime_error("--db " + o.db + ": no such database");
  }
  report::ReportOptions options;
  options.format = report::parse_image_format(o.format);
  options.threads = o.threads;
  for (const std::string& name : o.estimators) {
    if (!est::is_estimator_name(name)) est::make_estimator(name);  // throws naming the known set
    options.estimators.push_back(name);
  }
  db::Store store = open_results_database(o.db);  // read-only: a report never writes the database
  const report::ReportTarget target = report::resolve_report_target(store, o.target);
  // A new or empty directory, or one rig wrote before: never files of someone else's.
  io::claim_output_dir(o.out, "--out");
  report::ReportOutput out;
  std::string what;
  if (const auto* run = std::get_if<db::RunRecord>(&target)) {
    what = analysis::describe_run(*run);
    out = report::write_run_report(store, *run, o.out, options);
  } else {
    const auto& campaign = std::get<db::CampaignRecord>(target);
    what = "campaign " + std::to_string(campaign.id) + " (" + campaign.name + ")";
    out = report::write_campaign_report(store, campaign, o.out, options);
  }
  const double seconds =
      std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
  std::cout << "report of " << what << ": " << out.index.string() << " (" << out.pages.size()
            << " pages, " << out.files.size() / 4 << " figures) in " << seconds << " s\n";
}

void add_report_command(CLI::App& app) {
  auto options = std::make_shared<ReportCliOptions>();
  CLI::App* cmd = app.add_subcommand(
      "report", "HTML report with tables and the paper's figures of a run or a campaign");
  cmd->add_option("TARGET", options->target,
                  "Run (number, uuid prefix >= 4 characters, 'last') or campaign "
                  "(campaign:<id>, campaign:<uuid prefix or name>, or a bare uuid prefix or name "
                  "that no run matches)")
      ->required();
  cmd->add_option("--db", options->db, "Results database")->capture_default_str();
  cmd->add_option("--out", options->out,
                  "Output directory (index.html and figures): new, empty, or an earlier report's")
      ->required();
  cmd->add_option("--image-format", options->format,
                  "Image format the page shows (both are written)")
      ->check(CLI::IsMember({"png", "svg"}))
      ->capture_default_str();
  // The old name: --format means table|csv|json|jsonl everywhere else (docs/cli.md).
  cmd->add_option_function<std::string>(
         "--format",
         [options](const std::string& value) {
           log::warn("rig report --format is deprecated: use --image-format {}", value);
           options->format = value;
         },
         "Deprecated name of --image-format")
      ->check(CLI::IsMember({"png", "svg"}))
      ->group("");
  cmd->add_option("--estimators", options->estimators,
                  "Only these estimators (comma-separated or repeated; default: every one)")
      ->delimiter(',');
  cmd->add_option(
         "--threads", options->threads,
         "Workers for recomputed estimates (0: one per core; one gnuplot draws every figure)")
      ->check(count_in(0, 1024))
      ->capture_default_str();
  cmd->callback([options] { run_report(*options); });
}

const CommandRegistration kReportRegistration{95, add_report_command};

}  // namespace
}  // namespace imurig::cli
