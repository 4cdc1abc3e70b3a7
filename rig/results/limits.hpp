// Limits on metrics with a marginal band, as lab test frameworks give measurements (OpenHTF's
// validators: PASS inside the marginal band, MARGINAL inside the limits but outside the band,
// FAIL outside the limits or with no value). `rig compare --limits FILE` checks every newest
// analysis the filter selects against every limit that applies to it.
//
// File (TOML), one [[limit]] table per check:
//   [[limit]]
//   metric = "total_error_rmse_deg"   # required: a metric name (rig query metrics)
//   estimators = ["eskf", "pcf"]      # optional: default every estimator
//   init = "aligned"                  # optional: paper or aligned; default both
//   rate_dps = [0, 90]                # optional: inclusive range of the commanded rate
//   high = 5.0                        # FAIL above (at least one of low / high)
//   marginal_high = 3.0               # MARGINAL above, PASS at or below (within [low, high])
//   low = 0.0                         # FAIL below
//   marginal_low = 0.1                # MARGINAL below
// Bounds are inclusive: a value equal to `high` is not a FAIL, one equal to `marginal_high` is a
// PASS. Errors name the file, line and column ("limits.toml:4:1: unknown key 'hihg' ...").
#pragma once

#include <filesystem>
#include <optional>
#include <string>
#include <string_view>
#include <vector>

#include "db/store.hpp"
#include "rig/io/result_table.hpp"
#include "rig/results/metric_samples.hpp"
#include "rig/results/run_filter.hpp"

namespace imurig::results {

enum class Verdict { kPass, kMarginal, kFail };
std::string_view to_string(Verdict v);  // "PASS", "MARGINAL", "FAIL"

struct Limit {
  std::string metric;
  std::vector<std::string> estimators;  // empty: all
  std::optional<std::string> init_mode;
  std::optional<double> rate_min_dps;
  std::optional<double> rate_max_dps;
  std::optional<double> low;
  std::optional<double> marginal_low;
  std::optional<double> marginal_high;
  std::optional<double> high;
  int line = 0;  // of its [[limit]] header, for messages

  bool applies_to(const MetricSample& s) const;
  Verdict judge(double value) const;
  std::string describe() const;  // "[0, 5] marginal (.., 3]"
};

/// Parses a limits file; throws seq::ParseError (file:line:column) for invalid TOML, unknown
/// keys, wrong types, an unknown estimator or init mode, or inconsistent bounds
/// (low ≤ marginal_low ≤ marginal_high ≤ high).
std::vector<Limit> parse_limits(std::string_view text, const std::string& file_name);
std::vector<Limit> read_limits(const std::filesystem::path& path);

struct LimitCheck {
  MetricSample sample;  // the analysis and its value
  const Limit* limit = nullptr;
  Verdict verdict = Verdict::kPass;
};

struct LimitReport {
  std::vector<LimitCheck> checks;  // by run number, estimator, init mode, limit order
  std::size_t pass = 0, marginal = 0, fail = 0;
  Verdict overall() const;
  /// Per check: run, slot, name, rate, estimator, init, metric, value, limits, verdict.
  io::ResultTable checks_table() const;
  /// Per run (worst verdict of its checks): run, slot, name, rate, checks, pass, marginal, fail,
  /// verdict.
  io::ResultTable runs_table() const;
};

/// Checks the newest analyses of the runs `filter` selects against `limits` (the limits stay
/// owned by the caller and must outlive the report). Metric names are checked against the
/// database first (std::invalid_argument naming the limit's line).
LimitReport check_limits(db::Store& store, const RunFilter& filter,
                         const std::vector<Limit>& limits,
                         const std::string& limits_file = "limits");

}  // namespace imurig::results
