// Which runs a query or a comparison looks at (`rig query`, `rig compare`): time range, campaign,
// sequence, rate, devices, status, estimator and metric thresholds. A filter becomes a SQL WHERE
// clause whose every value is a bound parameter (SqlWhere): user text never becomes SQL, so a value
// with quotes, ';' or '%' matches itself and nothing else (no LIKE anywhere).
//
// The clause is written against these aliases, which every query that uses it must define:
//   r: runs, c: campaigns, and for analysis-level filters (estimator, init mode, metric
//   thresholds) a: the analysis row (the newest per run × estimator × init mode).
#pragma once

#include <cstdint>
#include <optional>
#include <string>
#include <string_view>
#include <variant>
#include <vector>

#include "db/sqlite.hpp"

namespace imurig::results {

/// A metric threshold such as "total_error_rmse_deg<2.5": name, comparison, value.
struct MetricCondition {
  std::string metric;
  std::string op;  // "<", "<=", ">", ">=", "="
  double value = 0.0;
};

/// Parses "name<value" (also <=, >, >=, =). Throws std::invalid_argument naming the text.
MetricCondition parse_metric_condition(std::string_view text);

struct RunFilter {
  /// Run start (or creation, for runs never started) at or after `since` and before `until`;
  /// ISO 8601 UTC "YYYY-MM-DD" or "YYYY-MM-DDTHH:MM[:SS]" with an optional "Z".
  std::optional<std::string> since;
  std::optional<std::string> until;
  /// Campaign name (exact), database id ("#3") or uuid prefix (≥ 4 hex characters).
  std::optional<std::string> campaign;
  /// Sequence: SHA-256 prefix (≥ 6 hex characters), exact path, or file name of the path.
  std::optional<std::string> sequence;
  std::optional<double> rate_min_dps;  // inclusive
  std::optional<double> rate_max_dps;  // inclusive
  std::optional<std::string> module_serial;
  std::optional<std::string> module_firmware;
  std::optional<std::string> sensor_firmware;
  std::vector<std::string> statuses;    // run statuses (db::RunStatus names); empty: any
  std::optional<std::string> kind;      // "rotation" or "static"
  bool latest_attempt_only = false;     // only the newest attempt of each campaign slot
  std::vector<std::string> estimators;  // empty: any
  std::optional<std::string> init_mode;
  std::vector<MetricCondition> metrics;  // all must hold (on the same analysis)
};

/// Parses "--rate" text: "90" (that rate, to 1e-6 °/s) or "18:90" (inclusive range, either end
/// may be empty). Negative rates are allowed (direction). Throws std::invalid_argument.
void parse_rate_filter(std::string_view text, RunFilter& filter);

/// Checks every field (dates, statuses, kind, estimator names, init mode, metric conditions)
/// and throws std::invalid_argument naming the option and value at fault.
void validate(const RunFilter& filter);

using SqlValue = std::variant<std::int64_t, double, std::string>;

/// A WHERE clause ("1" when nothing is filtered) and its positional parameters, in order.
struct SqlWhere {
  std::string sql = "1";
  std::vector<SqlValue> params;
};

/// The run-level part of the filter (everything but estimator, init mode and metrics).
SqlWhere run_where(const RunFilter& filter);
/// The analysis-level part, on alias `a` (estimator, init mode, metric thresholds).
SqlWhere analysis_where(const RunFilter& filter);
/// Run-level filter plus "the run has a newest analysis matching the analysis-level part" (for
/// run and campaign listings filtered by estimator or metric).
SqlWhere run_with_analysis_where(const RunFilter& filter);

/// How a query joins runs to campaigns: "CROSS JOIN" (runs drive the loop: their indexes serve
/// the rate, module, status and time filters and the run-number order, so a LIMIT stops early)
/// unless the filter selects campaigns by name or sequence, when "JOIN" lets SQLite start from
/// the few matching campaigns.
std::string_view runs_campaigns_join(const RunFilter& filter);

/// Binds `where.params` to `st` starting at parameter `first` (1-based); returns the next index.
int bind_all(db::Statement& st, const SqlWhere& where, int first = 1);

/// "a is the newest analysis of its run × estimator × init mode" (no later one exists), the
/// latest-analysis rule of the view v_latest_analyses, for queries that join analyses
/// themselves. Written as NOT EXISTS rather than a.id = (SELECT max(b.id) ...): the same rows,
/// and SQLite stops at the first later id in the analyses_by_run index instead of computing a
/// maximum per row (4-5 ms less for `rig query results --rate 90` on the 10,000-run database).
inline constexpr std::string_view kNewestAnalysisSql =
    "NOT EXISTS (SELECT 1 FROM analyses AS b WHERE b.run_id = a.run_id AND "
    "b.estimator = a.estimator AND b.init_mode = a.init_mode AND b.id > a.id)";

}  // namespace imurig::results
