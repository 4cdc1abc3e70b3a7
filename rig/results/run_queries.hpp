// The questions `rig query` answers about historic results, each as a ResultTable (aligned text,
// CSV, JSON or JSON lines): run attempts, campaigns, per-analysis results, and everything about one
// run. All go through indexes (db/migrations/0003_query_layer.sql); filters are bound parameters
// (run_filter.hpp).
#pragma once

#include <optional>
#include <string>
#include <string_view>
#include <vector>

#include "db/store.hpp"
#include "rig/io/result_table.hpp"
#include "rig/results/run_filter.hpp"

namespace imurig::results {

struct QueryLimits {
  std::optional<std::int64_t> limit;  // at most this many rows
  bool newest_first = false;          // default: oldest (lowest run number) first
};

/// One row per run attempt: run number, uuid prefix, campaign, slot, attempt, name, kind, rate,
/// status, exit reason, module serial and firmware, start time, duration, analyses stored.
/// Estimator / init / metric filters keep runs that have a newest analysis matching them.
io::ResultTable query_runs(db::Store& store, const RunFilter& filter,
                           const QueryLimits& limits = {});

/// One row per campaign with its progress (v_campaign_summary). Run-level filters keep campaigns
/// with at least one matching run.
io::ResultTable query_campaigns(db::Store& store, const RunFilter& filter,
                                const QueryLimits& limits = {});

/// One row per newest analysis (run × estimator × init mode) of the matching runs, with the
/// paper's Table 5 values and our headline errors, plus any `extra_metrics` columns by name.
io::ResultTable query_results(db::Store& store, const RunFilter& filter,
                              const std::vector<std::string>& extra_metrics = {},
                              const QueryLimits& limits = {});

/// Everything about one run (RUN as analysis::resolve_run: number, uuid prefix or "last"):
/// its fields, its events, its calibrations and its analyses, as titled tables.
struct RunDetail {
  std::string title;
  io::ResultTable fields{{{"field"}, {"value"}}};
  io::ResultTable events{{{"time"}, {"kind"}, {"reason"}}};
  io::ResultTable calibrations{{{"id", 0}, {"kind"}, {"method"}, {"status"}, {"value"}}};
  io::ResultTable analyses{{{"analysis", 0},
                            {"estimator"},
                            {"init"},
                            {"params"},
                            {"metrics", 0},
                            {"total_rmse_deg", 3},
                            {"created_at"}}};
};
RunDetail query_run(db::Store& store, std::string_view spec);

/// Every metric the analysis pipeline stores, with its unit (db/metric_rows.hpp): what --where,
/// --metric and limits files can name.
io::ResultTable metric_catalogue();
/// Throws UsageError (rig/common/usage_error.hpp) when `name` is not a metric known to the program
/// or stored in the database, listing the close ones.
void require_metric_name(db::Store& store, std::string_view option, std::string_view name);

}  // namespace imurig::results
