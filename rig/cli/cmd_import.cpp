// `rig import FILE.csv|FILE.bin --db FILE [--name NAME] [--campaign NAME] [--kind rotation|static]
// [--rate DPS] [--truth truth.csv] [--analyze]`: a recording made elsewhere as a new run
// (rig/exchange/run_import.hpp, docs/exchange.md). Prints the new run's number and uuid. With
// --analyze the pipeline runs at once (a rotation run needs --truth) and the run is complete;
// without it the run stays `recorded` for a later `rig analyze`.
#include <iostream>
#include <memory>
#include <stdexcept>
#include <string>

#include "db/store.hpp"
#include "rig/analysis/run_estimators.hpp"
#include "rig/analysis/stored_run.hpp"
#include "rig/cli/commands.hpp"
#include "rig/cli/option_checks.hpp"
#include "rig/common/version.hpp"
#include "rig/exchange/run_import.hpp"
#include "rig/io/json_output.hpp"
#include "rig/io/result_table.hpp"

namespace imurig::cli {
namespace {

struct ImportCliOptions {
  std::string file;
  std::string db = "rig.db";
  std::string name;
  std::string campaign;
  std::string kind = "rotation";
  double rate_dps = 0.0;
  std::string truth;
  bool analyze = false;
  bool accept_damaged = false;
  std::string format = "table";
};

// The imported run as a record, for --format csv|json|jsonl (docs/cli.md).
void print_import_record(const ImportCliOptions& o, const exchange::ImportResult& r,
                         std::size_t analyses, bool completed) {
  io::write_json_result(
      std::cout,
      {{"run", r.run.run_number},
       {"uuid", r.run.uuid},
       {"campaign", r.campaign},
       {"new_campaign", r.new_campaign},
       {"reused", r.reused},
       {"file", o.file},
       {"gyro_samples", r.gyro_samples},
       {"truth", r.truth.has_value()},
       {"status", completed ? std::string("complete") : std::string(db::to_string(r.run.status))},
       {"analyses", analyses}},
      io::parse_output_format(o.format));
}

bool has_orientation_scores(const analysis::StoredAnalysis& a) {
  return !a.result.analyses.empty() && a.result.analyses.front().orientation.has_value();
}

// Against an attitude truth: each analysis's BROAD scores (moving samples, no heading offset), as
// `rig estimate --truth` prints them for one estimator.
io::ResultTable orientation_table(const analysis::StoredAnalysis& a) {
  io::ResultTable table({{"estimator"},
                         {"init"},
                         {"total_deg", 3},
                         {"heading_deg", 3},
                         {"inclination_deg", 3},
                         {"scored", 0}});
  for (const analysis::EstimatorAnalysis& e : a.result.analyses) {
    const analysis::OrientationScores& s = *e.orientation;
    table.add_row({e.estimator, std::string(analysis::to_string(e.init)), s.total_deg,
                   s.heading_deg, s.inclination_deg, static_cast<std::int64_t>(s.scored)});
  }
  return table;
}

void run_import(const ImportCliOptions& o) {
  exchange::ImportOptions options;
  options.file = o.file;
  options.name = o.name;
  options.campaign = o.campaign;
  options.kind = db::parse_run_kind(o.kind);
  options.rate_dps = o.rate_dps;
  if (!o.truth.empty()) options.truth = o.truth;
  options.program_version = imurig::program_version();
  options.accept_damaged = o.accept_damaged;
  if (o.analyze && options.kind == db::RunKind::kRotation && !options.truth) {
    throw UsageError("--analyze: a rotation run needs --truth truth.csv for its metrics");
  }
  // Read and check first: a refused import leaves no trace, not even a new empty database.
  const exchange::PreparedImport prepared = exchange::prepare_import(options);
  refuse_non_database(o.db);
  db::Store store(o.db);
  const exchange::ImportResult r = exchange::store_import(store, options, prepared);
  const bool table = o.format == "table";
  if (table) std::cout << "run " << r.run.run_number << " " << r.run.uuid << "\n";
  if (r.reused) {
    std::cerr << analysis::describe_run(r.run) << ": " << o.file
              << " is already stored (same bytes, CRC-32 and size) as this run, status "
              << db::to_string(r.run.status) << "; not stored again\n";
    if (!o.analyze || r.run.status == db::RunStatus::kComplete) {
      if (!table) print_import_record(o, r, 0, false);
      return;
    }
  } else {
    std::cerr << analysis::describe_run(r.run) << ": imported " << o.file << " (" << r.gyro_samples
              << " gyro samples" << (r.truth ? ", truth stored" : ", no truth") << ") into "
              << (r.new_campaign ? "new " : "") << "campaign " << r.campaign << "\n";
  }
  if (prepared.damaged) {
    std::cerr << "  flagged: damaged recording (" << *prepared.damaged << ")\n";
  }
  if (!o.analyze) {
    if (options.kind == db::RunKind::kRotation && !r.truth) {
      std::cerr << "  status recorded; its metrics need a truth (import again with --truth)\n";
    }
    if (!table) print_import_record(o, r, 0, false);
    return;
  }
  const analysis::StoredAnalysis a = analysis::analyse_stored_run(store, r.run.id, {});
  store.mark_run_complete(r.run.id);
  if (a.is_static) {
    std::cerr << "  " << a.noise_models.size() << " noise models stored (Allan analysis)\n";
  } else {
    std::cerr << "  " << a.analyses.size() << " analyses stored\n";
    if (table && has_orientation_scores(a))
      orientation_table(a).write(std::cout, io::OutputFormat::kTable);
  }
  if (!table) print_import_record(o, r, a.analyses.size(), true);
}

void add_import_command(CLI::App& app) {
  auto o = std::make_shared<ImportCliOptions>();
  CLI::App* cmd = app.add_subcommand(
      "import", "Add a recording made elsewhere (samples .csv or module .bin) as a new run");
  cmd->add_option("FILE", o->file, "Samples CSV (docs/exchange.md) or module recording .bin")
      ->required();
  cmd->add_option("--db", o->db, "Results database")->capture_default_str();
  cmd->add_option("--name", o->name, "Run name (default: the file's stem)");
  cmd->add_option("--campaign", o->campaign,
                  "Add to this import campaign (created when missing; default: a new one)");
  cmd->add_option("--kind", o->kind, "Run kind")
      ->check(CLI::IsMember({"rotation", "static"}))
      ->capture_default_str();
  cmd->add_option("--rate", o->rate_dps, "Main table rate, deg/s (informational; 0 to 10000)")
      ->check(finite_in(0.0, 10000.0))
      ->capture_default_str();
  cmd->add_option("--truth", o->truth,
                  "Truth CSV: the exported truth.csv layout, or an attitude series "
                  "t_s,qw,qx,qy,qz[,moving] (NED) scored with BROAD's metric");
  cmd->add_flag("--analyze", o->analyze, "Analyse the run right away (and mark it complete)");
  cmd->add_flag("--accept-damaged", o->accept_damaged,
                "Store a .bin that does not decode complete (truncated, bad blocks, garbage after "
                "its end); the run is flagged as damaged");
  add_format_option(cmd, o->format, "Output format of the imported run's record");
  cmd->callback([o] { run_import(*o); });
}

const CommandRegistration kImportRegistration{97, add_import_command};

}  // namespace
}  // namespace imurig::cli
