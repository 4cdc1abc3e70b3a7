// Analysis pipeline benchmark: one stored 10-minute run (paper profile, 90 °/s × 65 revolutions
// after 100 s of rest, recorded by the simulated module and downloaded by the real client) analysed
// from the database with every estimator in both init modes:
//  - BM_PipelineStoredRun/threads: wall time of analyse_stored_run (load + CRC, decode,
//    calibrate, estimators, metrics, store); counters give each stage's share in percent and
//    its milliseconds;
//  - BM_PipelineDatabaseSize/estimates: bytes of the .db (checkpointed) after storing the
//    recording and truth, and after the 10 analyses, without (0) or with (1) per-sample
//    estimates.
#include <benchmark/benchmark.h>

#include <unistd.h>

#include <filesystem>
#include <string>

#include "db/store.hpp"
#include "rig/analysis/stored_run.hpp"
#include "rig/sim/table_profile.hpp"
#include "tests/rig/analysis/stored_run_fixture.hpp"

namespace {

namespace analysis = imurig::analysis;
namespace db = imurig::db;
namespace fs = std::filesystem;

const analysis::testing::SimulatedRecording& ten_minutes() {
  static const imurig::sim::ScriptedProfile profile =
      imurig::sim::paper_scenario_profile(90.0, 65.0, 100.0, 600.0);
  static const analysis::testing::SimulatedRecording rec =
      analysis::testing::record_simulated(&profile, 600.0, 3, "bench600");
  return rec;
}

fs::path fresh_db(const std::string& tag) {
  const fs::path dir = fs::temp_directory_path() /
                       ("imurig_bench_pipeline_" + tag + "_" + std::to_string(::getpid()));
  fs::remove_all(dir);
  fs::create_directories(dir);
  return dir / "rig.db";
}

double db_bytes(db::Store& store, const fs::path& path) {
  store.database().exec("PRAGMA wal_checkpoint(TRUNCATE)");
  return static_cast<double>(fs::file_size(path));
}

void BM_PipelineStoredRun(benchmark::State& state) {
  const auto& rec = ten_minutes();
  analysis::StoredRunOptions options;
  options.pipeline.threads = static_cast<unsigned>(state.range(0));
  analysis::StageTimes sum;
  double n = 0.0;
  for (auto _ : state) {
    state.PauseTiming();
    const fs::path path = fresh_db("t" + std::to_string(state.range(0)));
    {
      db::Store store(path);
      const auto run = analysis::testing::store_simulated(
          store, rec, "rate-90", db::RunKind::kRotation, 90.0, 65.0, 600.0);
      state.ResumeTiming();
      const analysis::StoredAnalysis a = analysis::analyse_stored_run(store, run.run, options);
      state.PauseTiming();
      if (a.analyses.size() != 10) state.SkipWithError("expected 10 analyses");
      sum.load_s += a.times.load_s;
      sum.decode_s += a.times.decode_s;
      sum.calibrate_s += a.times.calibrate_s;
      sum.estimators_s += a.times.estimators_s;
      sum.metrics_s += a.times.metrics_s;
      sum.store_s += a.times.store_s;
      n += 1.0;
    }
    fs::remove_all(path.parent_path());
    state.ResumeTiming();
  }
  const double total = sum.total_s();
  auto stage = [&](const char* name, double s) {
    state.counters[std::string(name) + "_pct"] = 100.0 * s / total;
    state.counters[std::string(name) + "_ms"] = 1e3 * s / n;
  };
  stage("load", sum.load_s);
  stage("decode", sum.decode_s);
  stage("calibrate", sum.calibrate_s);
  stage("estimators", sum.estimators_s);
  stage("metrics", sum.metrics_s);
  stage("store", sum.store_s);
  state.counters["gyro_samples"] = static_cast<double>(rec.truth.size());
}
BENCHMARK(BM_PipelineStoredRun)
    ->Arg(1)
    ->Arg(2)
    ->Iterations(3)
    ->Unit(benchmark::kMillisecond)
    ->UseRealTime();

void BM_PipelineDatabaseSize(benchmark::State& state) {
  const auto& rec = ten_minutes();
  analysis::StoredRunOptions options;
  options.pipeline.threads = 2;
  options.store_estimates = state.range(0) != 0;
  double before = 0.0, after = 0.0;
  for (auto _ : state) {
    const fs::path path = fresh_db("size" + std::to_string(state.range(0)));
    {
      db::Store store(path);
      const auto run = analysis::testing::store_simulated(
          store, rec, "rate-90", db::RunKind::kRotation, 90.0, 65.0, 600.0);
      before = db_bytes(store, path);
      analysis::analyse_stored_run(store, run.run, options);
      after = db_bytes(store, path);
    }
    fs::remove_all(path.parent_path());
  }
  state.counters["recording_bytes"] = static_cast<double>(rec.bytes.size());
  state.counters["db_bytes_recording_truth"] = before;
  state.counters["db_bytes_with_analyses"] = after;
  state.counters["analyses_bytes"] = after - before;
}
BENCHMARK(BM_PipelineDatabaseSize)
    ->Arg(0)
    ->Arg(1)
    ->Iterations(1)
    ->Unit(benchmark::kMillisecond)
    ->UseRealTime();

}  // namespace
