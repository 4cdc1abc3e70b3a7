// Storing one run the way the campaign engine does (the database size and time per run):
// a 10-minute recording (~1.5 MB of module file), its truth at 100 Hz (60,000 samples), and
// 8 estimators × 2 init modes with ~40 metrics each, every stage its own transaction with
// synchronous=FULL. Counters: milliseconds per stage and database bytes per run; the /1 variant
// also stores every analysis's per-sample estimates.
#include <benchmark/benchmark.h>
#include <stdlib.h>

#include <chrono>
#include <cmath>
#include <filesystem>
#include <random>
#include <string>
#include <vector>

#include "db/metric_rows.hpp"
#include "db/store.hpp"

namespace {

using namespace imurig;
using Clock = std::chrono::steady_clock;

constexpr std::size_t kRecordingBytes = 1'500'000;
constexpr std::size_t kSamples = 60'000;  // 10 min at 100 Hz
constexpr int kEstimators = 8;

struct RunData {
  std::vector<std::uint8_t> recording;
  std::vector<est::TruthSample> truth;
  std::vector<est::EstimateSample> estimates;
  std::vector<db::MetricValue> metrics;
};

RunData make_run_data() {
  RunData d;
  std::mt19937_64 rng(5);
  d.recording.resize(kRecordingBytes);
  for (auto& b : d.recording) b = static_cast<std::uint8_t>(rng() >> 56);
  d.truth.resize(kSamples);
  d.estimates.resize(kSamples);
  // Uniform ±1e-3 from the raw bits (std:: distributions differ between standard libraries).
  auto noise = [](std::mt19937_64& g) {
    return (static_cast<double>(g() >> 11) * 0x1p-53 - 0.5) * 2e-3;
  };
  for (std::size_t i = 0; i < kSamples; ++i) {
    const double a = 0.0157 * static_cast<double>(i) * 0.01;
    d.truth[i].t_ns = static_cast<std::int64_t>(i) * 10'000'000;
    d.truth[i].q_wb = Quat(std::cos(a), 0.0, 0.0, std::sin(a));
    d.truth[i].table_rate_rad_s = 1.57;
    d.truth[i].in_motion = i > 10'000 && i < 32'000;
    d.estimates[i].t_ns = d.truth[i].t_ns;
    d.estimates[i].q_wb = Quat(std::cos(a + noise(rng)), noise(rng), noise(rng), std::sin(a));
    d.estimates[i].gyro_bias = Vec3(noise(rng), noise(rng), noise(rng));
  }
  est::RunMetrics m;
  m.gyro_bias_rmse_rad_s = Vec3(1e-4, 2e-4, 3e-4);
  m.settling_status = est::SettlingStatus::kSettled;
  m.settling_time_s = 4.5;
  m.container_acceleration = est::ContainerAccelerationError{Vec3(0.1, 0.2, 0.3), 0.4, 60'000};
  d.metrics = db::metric_rows(m);
  // Diagnostics counters as metrics bring it to ~40 per analysis.
  for (int k = static_cast<int>(d.metrics.size()); k < 40; ++k) {
    d.metrics.push_back({"diag_counter_" + std::to_string(k), static_cast<double>(k), "count"});
  }
  return d;
}

std::filesystem::path temp_dir() {
  std::string pattern = (std::filesystem::temp_directory_path() / "imurig-bench-XXXXXX").string();
  if (mkdtemp(pattern.data()) == nullptr) throw std::runtime_error("mkdtemp failed");
  return pattern;
}

double ms_since(Clock::time_point t0) {
  return std::chrono::duration<double, std::milli>(Clock::now() - t0).count();
}

void BM_StoreOneRun(benchmark::State& state) {
  const bool with_estimates = state.range(0) != 0;
  static const RunData data = make_run_data();
  const auto dir = temp_dir();
  const auto path = dir / "bench.db";
  double recording_ms = 0, truth_ms = 0, analyses_ms = 0, status_ms = 0;
  std::int64_t runs = 0;
  {
    db::Store store(path);
    db::NewCampaign nc;
    nc.name = "bench";
    nc.sequence_text = "bench";
    nc.program_version = "bench";
    const auto campaign = store.create_campaign(nc, {});
    db::NewRun nr;
    nr.name = "rate-90";
    nr.rate_dps = 90.0;
    nr.record_s = 600.0;
    for (auto _ : state) {
      auto t0 = Clock::now();
      const db::RunId run = store.add_run(campaign.id, nr);
      store.mark_run_started(run, db::DeviceIdentity{.module_serial = "M-1"});
      status_ms += ms_since(t0);

      t0 = Clock::now();
      store.store_recording(run, db::NewRecording{.bytes = data.recording});
      recording_ms += ms_since(t0);

      t0 = Clock::now();
      const db::TruthId truth = store.store_truth(
          run, db::NewTruth{.method = "simulation", .series = data.truth, .program_version = "b"});
      truth_ms += ms_since(t0);

      t0 = Clock::now();
      for (int e = 0; e < kEstimators; ++e) {
        for (const char* init : {"paper", "aligned"}) {
          db::NewAnalysis a;
          a.truth_id = truth;
          a.estimator = "estimator-" + std::to_string(e);
          a.init_mode = init;
          a.params = {{"k_p", 3.6}, {"k_i", 0.2}, {"acc_sigma", 0.05}};
          a.params_fingerprint = "acc_sigma=0.05;k_i=0.2;k_p=3.6";
          a.program_version = "bench";
          a.metrics = data.metrics;
          if (with_estimates) a.estimates = data.estimates;
          store.store_analysis(run, a);
        }
      }
      analyses_ms += ms_since(t0);

      t0 = Clock::now();
      store.mark_run_complete(run);
      status_ms += ms_since(t0);
      ++runs;
    }
    store.database().exec("PRAGMA wal_checkpoint(TRUNCATE)");
  }
  const auto bytes = std::filesystem::file_size(path);
  const double n = static_cast<double>(runs);
  state.counters["recording_ms"] = recording_ms / n;
  state.counters["truth_ms"] = truth_ms / n;
  state.counters["analyses_ms"] = analyses_ms / n;
  state.counters["status_ms"] = status_ms / n;
  state.counters["db_MB_per_run"] = static_cast<double>(bytes) / n / 1e6;
  state.counters["runs"] = n;
  std::filesystem::remove_all(dir);
}
BENCHMARK(BM_StoreOneRun)->Arg(0)->Arg(1)->Unit(benchmark::kMillisecond)->Iterations(10);

// What `rig analyze` reads back before re-running a run: the recording (CRC-checked), the truth
// and every stored analysis with its metrics.
void BM_LoadOneRun(benchmark::State& state) {
  static const RunData data = make_run_data();
  const auto dir = temp_dir();
  {
    db::Store store(dir / "bench.db");
    db::NewCampaign nc;
    nc.name = "bench";
    nc.program_version = "bench";
    db::NewRun nr;
    nr.name = "rate-90";
    const auto c = store.create_campaign(nc, std::vector<db::NewRun>{nr});
    const db::RunId run = c.run_ids[0];
    store.mark_run_started(run, {});
    store.store_recording(run, db::NewRecording{.bytes = data.recording});
    store.store_truth(run, {.method = "simulation", .series = data.truth, .program_version = "b"});
    for (int e = 0; e < 2 * kEstimators; ++e) {
      db::NewAnalysis a;
      a.estimator = "estimator-" + std::to_string(e);
      a.init_mode = "paper";
      a.program_version = "bench";
      a.metrics = data.metrics;
      store.store_analysis(run, a);
    }
    for (auto _ : state) {
      auto rec = store.load_recording(run);
      auto truth = store.load_truth(run);
      auto analyses = store.load_analyses(run);
      benchmark::DoNotOptimize(rec->bytes.data());
      benchmark::DoNotOptimize(truth->series.data());
      benchmark::DoNotOptimize(analyses.data());
    }
  }
  std::filesystem::remove_all(dir);
}
BENCHMARK(BM_LoadOneRun)->Unit(benchmark::kMillisecond);

}  // namespace
