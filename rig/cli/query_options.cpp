#include "rig/cli/query_options.hpp"

#include "rig/cli/commands.hpp"
#include "rig/cli/option_checks.hpp"

#include <filesystem>
#include <sstream>
#include <stdexcept>

namespace imurig::cli {
namespace {

std::optional<std::string> optional_text(const std::string& s) {
  if (s.empty()) return std::nullopt;
  return s;
}

// "--status failed,interrupted" and "--status failed --status interrupted" both work.
std::vector<std::string> split_commas(const std::vector<std::string>& values) {
  std::vector<std::string> out;
  for (const std::string& v : values) {
    std::stringstream in(v);
    std::string part;
    while (std::getline(in, part, ',')) {
      if (!part.empty()) out.push_back(part);
    }
  }
  return out;
}

}  // namespace

// A filter the results layer refuses (a bad date, rate range, status, estimator or --where) is a
// wrong command line: exit status 2, the message naming the option as the results layer wrote it.
results::RunFilter FilterOptions::to_filter() const {
  try {
    return build_filter();
  } catch (const UsageError&) {
    throw;
  } catch (const std::invalid_argument& e) {
    throw UsageError(e.what());
  }
}

results::RunFilter FilterOptions::build_filter() const {
  results::RunFilter f;
  f.since = optional_text(since);
  f.until = optional_text(until);
  f.campaign = optional_text(campaign);
  f.sequence = optional_text(sequence);
  if (!rate.empty()) results::parse_rate_filter(rate, f);
  f.module_serial = optional_text(module);
  f.module_firmware = optional_text(firmware);
  f.sensor_firmware = optional_text(sensor_firmware);
  f.statuses = split_commas(statuses);
  f.kind = optional_text(kind);
  f.latest_attempt_only = latest;
  f.estimators = split_commas(estimators);
  f.init_mode = optional_text(init);
  for (const std::string& w : where) f.metrics.push_back(results::parse_metric_condition(w));
  results::validate(f);
  return f;
}

void add_filter_options(CLI::App& cmd, FilterOptions& o) {
  cmd.add_option("--db", o.db, "Results database")->capture_default_str();
  cmd.add_option("--since", o.since, "Runs started at or after (ISO 8601 UTC: 2026-03-01)");
  cmd.add_option("--until", o.until, "Runs started before (ISO 8601 UTC)");
  cmd.add_option("--campaign", o.campaign, "Campaign name, #id or uuid prefix");
  cmd.add_option("--sequence", o.sequence, "Sequence file (path or name) or SHA-256 prefix");
  cmd.add_option("--rate", o.rate, "Commanded rate in deg/s (90) or range (18:90, 90:)");
  cmd.add_option("--module", o.module, "Module serial");
  cmd.add_option("--firmware", o.firmware, "Module firmware version");
  cmd.add_option("--sensor-firmware", o.sensor_firmware, "Sensor (BNO055) firmware revision");
  cmd.add_option("--status", o.statuses,
                 "Run status (pending, running, recorded, analysed, complete, failed, "
                 "interrupted, skipped; comma-separated or repeated)");
  cmd.add_option("--kind", o.kind, "rotation or static");
  cmd.add_flag("--latest", o.latest, "Only the newest attempt of each campaign slot");
  cmd.add_option("--estimator", o.estimators, "Estimator (comma-separated or repeated)");
  cmd.add_option("--init", o.init, "Init mode: paper or aligned");
  cmd.add_option("--where", o.where,
                 "Metric threshold on the same analysis, e.g. total_error_rmse_deg<2 (repeatable)");
}

void add_format_option(CLI::App& cmd, std::string& format) {
  add_format_option(&cmd, format);
}

db::Store open_results_database(const std::string& path) {
  if (!std::filesystem::exists(path)) {
    throw std::runtime_error("--db " + path + ": no such database");
  }
  {
    // A read-only connection cannot migrate: say what to do instead of SQLite's "attempt to
    // write a readonly database".
    db::OpenOptions probe;
    probe.read_only = true;
    db::Database db = db::Database::open(path, probe);
    const int version = db.user_version();
    if (version < db::latest_schema_version()) {
      throw std::runtime_error(
          "--db " + path + ": schema version " + std::to_string(version) +
          ", older than this rig's " + std::to_string(db::latest_schema_version()) +
          "; upgrade it first with `rig db migrate --db " + path + "` (a backup copy is kept)");
    }
  }
  db::StoreOptions options;
  options.open.read_only = true;
  return db::Store(path, options);
}

}  // namespace imurig::cli
