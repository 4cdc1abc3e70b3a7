// Benchmarks on a 10,000-run database (docs/results.md, "Scale"; rig db generate: 100 campaigns ×
// 100 runs, every estimator × init mode with the full metric set, raw bytes for 1 %): the common
// queries of `rig query` and `rig compare` through the library, as the CLI runs them (read-only
// store, the same SQL). The database is generated once into $IMURIG_BENCH_SCALE_DB (default
// /tmp/imurig-bench-scale-10000.db; about 2–3 minutes) and reused by later runs.
//
//   ./build/release/tests/bench/imurig_bench --benchmark_filter=BM_Query --benchmark_min_time=1
//
// The CLI's own wall time (process start, open, query, print) is measured with hyperfine, see
// docs/results.md.
#include <benchmark/benchmark.h>

#include <cstdlib>
#include <filesystem>
#include <iostream>
#include <string>

#include "db/store.hpp"
#include "rig/results/compare.hpp"
#include "rig/results/limits.hpp"
#include "rig/results/run_queries.hpp"
#include "rig/results/scale_database.hpp"

namespace {

using namespace imurig;

const std::filesystem::path& scale_database() {
  static const std::filesystem::path path = [] {
    const char* env = std::getenv("IMURIG_BENCH_SCALE_DB");
    std::filesystem::path p = env ? env : "/tmp/imurig-bench-scale-10000.db";
    if (!std::filesystem::exists(p)) {
      std::cerr << "generating " << p << " (10,000 runs) ...\n";
      const results::ScaleDatabaseReport r = results::generate_scale_database(p, {});
      std::cerr << "  " << r.runs << " runs, " << r.analyses << " analyses, " << r.metrics
                << " metrics, " << r.file_bytes / 1000000 << " MB in " << r.seconds << " s\n";
    }
    return p;
  }();
  return path;
}

db::Store open_read_only() {
  db::StoreOptions options;
  options.open.read_only = true;
  return db::Store(scale_database(), options);
}

void BM_QueryResultsByRateAndEstimator(benchmark::State& state) {
  db::Store store = open_read_only();
  results::RunFilter f;
  results::parse_rate_filter("90", f);
  f.estimators = {"eskf"};
  std::size_t rows = 0;
  for (auto _ : state) {
    const io::ResultTable t = results::query_results(store, f);
    rows = t.rows().size();
    benchmark::DoNotOptimize(rows);
  }
  state.counters["rows"] = static_cast<double>(rows);
}
BENCHMARK(BM_QueryResultsByRateAndEstimator)->Unit(benchmark::kMillisecond);

void BM_QueryRunsByRateAndModule(benchmark::State& state) {
  db::Store store = open_read_only();
  results::RunFilter f;
  results::parse_rate_filter("90", f);
  f.module_serial = "HZDR-M03";
  std::size_t rows = 0;
  for (auto _ : state) {
    rows = results::query_runs(store, f).rows().size();
    benchmark::DoNotOptimize(rows);
  }
  state.counters["rows"] = static_cast<double>(rows);
}
BENCHMARK(BM_QueryRunsByRateAndModule)->Unit(benchmark::kMillisecond);

void BM_QueryFailedRuns(benchmark::State& state) {
  db::Store store = open_read_only();
  results::RunFilter f;
  f.statuses = {"failed", "interrupted"};
  std::size_t rows = 0;
  for (auto _ : state) {
    rows = results::query_runs(store, f).rows().size();
    benchmark::DoNotOptimize(rows);
  }
  state.counters["rows"] = static_cast<double>(rows);
}
BENCHMARK(BM_QueryFailedRuns)->Unit(benchmark::kMillisecond);

void BM_QueryCompareCampaign(benchmark::State& state) {
  db::Store store = open_read_only();
  results::RunFilter f;
  f.campaign = "scale-050";
  std::size_t rows = 0;
  for (auto _ : state) {
    const io::ResultTable t =
        results::estimators_by_rate(results::fetch_metric(store, f, "total_error_rmse_deg"));
    rows = t.rows().size();
    benchmark::DoNotOptimize(rows);
  }
  state.counters["rows"] = static_cast<double>(rows);
}
BENCHMARK(BM_QueryCompareCampaign)->Unit(benchmark::kMillisecond);

void BM_QueryComparePaperTable5Campaign(benchmark::State& state) {
  db::Store store = open_read_only();
  results::RunFilter f;
  f.campaign = "scale-050";
  for (auto _ : state) {
    benchmark::DoNotOptimize(results::paper_table5(store, f, "paper").rows().size());
  }
}
BENCHMARK(BM_QueryComparePaperTable5Campaign)->Unit(benchmark::kMillisecond);

void BM_QueryAcrossFirmware(benchmark::State& state) {
  db::Store store = open_read_only();
  results::RunFilter f;
  results::parse_rate_filter("90", f);
  f.estimators = {"eskf"};
  f.init_mode = "paper";
  for (auto _ : state) {
    const io::ResultTable t = results::metric_across(
        results::fetch_metric(store, f, "total_error_rmse_deg"), results::GroupBy::kModuleFirmware);
    benchmark::DoNotOptimize(t.rows().size());
  }
}
BENCHMARK(BM_QueryAcrossFirmware)->Unit(benchmark::kMillisecond);

void BM_QueryLimitsCampaign(benchmark::State& state) {
  db::Store store = open_read_only();
  const auto limits = results::parse_limits(
      "[[limit]]\nmetric = \"total_error_rmse_deg\"\nmarginal_high = 2\nhigh = 5\n"
      "[[limit]]\nmetric = \"settling_time_s\"\nhigh = 10\n",
      "limits.toml");
  results::RunFilter f;
  f.campaign = "scale-050";
  std::size_t checks = 0;
  for (auto _ : state) {
    checks = results::check_limits(store, f, limits).checks.size();
    benchmark::DoNotOptimize(checks);
  }
  state.counters["checks"] = static_cast<double>(checks);
}
BENCHMARK(BM_QueryLimitsCampaign)->Unit(benchmark::kMillisecond);

}  // namespace
