// The filter options `rig query` and `rig compare` share (rig/results/run_filter.hpp), and how
// both open the results database (read-only: a query never changes or creates the file).
#pragma once

#include <memory>
#include <optional>
#include <string>
#include <vector>

#include <CLI/CLI.hpp>

#include "db/store.hpp"
#include "rig/io/result_table.hpp"
#include "rig/results/run_filter.hpp"

namespace imurig::cli {

struct FilterOptions {
  std::string db = "rig.db";
  std::string since, until, campaign, sequence, rate, module, firmware, sensor_firmware, kind, init;
  std::vector<std::string> statuses;
  std::vector<std::string> estimators;
  std::vector<std::string> where;
  bool latest = false;

  /// The filter; a value the results layer refuses throws UsageError (exit status 2).
  results::RunFilter to_filter() const;

 private:
  results::RunFilter build_filter() const;
};

/// Adds --db, --since, --until, --campaign, --sequence, --rate, --module, --firmware,
/// --sensor-firmware, --status, --kind, --latest, --estimator, --init, --where to `cmd`.
void add_filter_options(CLI::App& cmd, FilterOptions& options);

/// Adds --format table|csv|json|jsonl.
void add_format_option(CLI::App& cmd, std::string& format);

/// Opens `path` read-only; a missing file is an error naming it.
db::Store open_results_database(const std::string& path);

}  // namespace imurig::cli
