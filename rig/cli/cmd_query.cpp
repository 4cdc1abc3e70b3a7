// `rig query runs|campaigns|results|run|metrics`: historic results from the database as an aligned
// table, CSV, JSON or JSON lines (rig/results/run_queries.hpp). Read-only.
#include <iostream>
#include <memory>
#include <string>

#include "rig/cli/commands.hpp"
#include "rig/cli/query_options.hpp"
#include "rig/results/run_queries.hpp"

namespace imurig::cli {
namespace {

struct QueryOptions {
  FilterOptions filter;
  std::string format = "table";
  std::int64_t limit = 0;  // 0: no limit
  bool newest_first = false;
  std::vector<std::string> metrics;  // extra result columns
  std::string run;                   // `rig query run RUN`
};

results::QueryLimits limits_of(const QueryOptions& o) {
  results::QueryLimits l;
  if (o.limit > 0) l.limit = o.limit;
  l.newest_first = o.newest_first;
  return l;
}

void print_titled(const std::string& title, const io::ResultTable& table, io::OutputFormat format) {
  if (format == io::OutputFormat::kTable) {
    std::cout << "\n" << title << "\n";
    if (table.rows().empty()) {
      std::cout << "(none)\n";
      return;
    }
  }
  table.write(std::cout, format);
}

CLI::App* add_listing(CLI::App& query, const std::string& name, const std::string& help,
                      const std::shared_ptr<QueryOptions>& o) {
  CLI::App* cmd = query.add_subcommand(name, help);
  add_filter_options(*cmd, o->filter);
  add_format_option(*cmd, o->format);
  cmd->add_option("--limit", o->limit, "At most this many rows");
  cmd->add_flag("--newest-first", o->newest_first, "Newest first (default: oldest first)");
  return cmd;
}

}  // namespace

void add_query_command(CLI::App& app) {
  CLI::App* query = app.add_subcommand(
      "query", "Historic results: runs, campaigns, per-analysis results, one run in full");
  query->require_subcommand(1);

  auto runs = std::make_shared<QueryOptions>();
  add_listing(*query, "runs", "Run attempts (status, reason, devices, times)", runs)
      ->callback([runs] {
        const results::RunFilter filter = runs->filter.to_filter();  // usage errors first
        db::Store store = open_results_database(runs->filter.db);
        results::query_runs(store, filter, limits_of(*runs))
            .write(std::cout, io::parse_output_format(runs->format));
      });

  auto campaigns = std::make_shared<QueryOptions>();
  add_listing(*query, "campaigns", "Campaigns with their progress (having a matching run)",
              campaigns)
      ->callback([campaigns] {
        const results::RunFilter filter = campaigns->filter.to_filter();  // usage errors first
        db::Store store = open_results_database(campaigns->filter.db);
        results::query_campaigns(store, filter, limits_of(*campaigns))
            .write(std::cout, io::parse_output_format(campaigns->format));
      });

  auto res = std::make_shared<QueryOptions>();
  add_listing(*query, "results",
              "Newest analysis per run x estimator x init: Table 5 values and headline errors", res)
      ->add_option("--metric", res->metrics, "Also this metric as a column (repeatable)");
  query->get_subcommand("results")->callback([res] {
    const results::RunFilter filter = res->filter.to_filter();  // usage errors first
    db::Store store = open_results_database(res->filter.db);
    results::query_results(store, filter, res->metrics, limits_of(*res))
        .write(std::cout, io::parse_output_format(res->format));
  });

  auto one = std::make_shared<QueryOptions>();
  CLI::App* run = query->add_subcommand("run",
                                        "One run in full: fields, events, calibrations, "
                                        "analyses");
  run->add_option("RUN", one->run, "Run number, run uuid prefix (>= 4 characters) or 'last'")
      ->required();
  run->add_option("--db", one->filter.db, "Results database")->capture_default_str();
  add_format_option(*run, one->format);
  run->callback([one] {
    db::Store store = open_results_database(one->filter.db);
    const results::RunDetail d = results::query_run(store, one->run);
    const io::OutputFormat format = io::parse_output_format(one->format);
    if (format == io::OutputFormat::kTable) std::cout << d.title << "\n";
    print_titled("fields", d.fields, format);
    print_titled("events", d.events, format);
    print_titled("calibrations", d.calibrations, format);
    print_titled("analyses", d.analyses, format);
  });

  auto metrics = std::make_shared<std::string>("table");
  CLI::App* list = query->add_subcommand("metrics",
                                         "Metric names and units (for --where, "
                                         "--metric and limits files)");
  add_format_option(*list, *metrics);
  list->callback([metrics] {
    results::metric_catalogue().write(std::cout, io::parse_output_format(*metrics));
  });
}

namespace {
const CommandRegistration kQueryRegistration{88, add_query_command};
}  // namespace

}  // namespace imurig::cli
