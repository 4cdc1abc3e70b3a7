// The campaign benchmark (docs/campaign.md, "Benchmark"): sequences/table4.toml (the paper's five
// 10-minute runs) on the simulated rig, virtual time, end to end — simulated stage and module
// behind the real drivers, every recording downloaded through the module protocol, the truth
// reconstructed, every estimator in both init modes, everything stored in SQLite. Target: ≤ 10 s
// wall on the 2-core build machine.
// Counters give the split by stage (seconds per campaign) and the database size.
#include <benchmark/benchmark.h>

#include <unistd.h>

#include <filesystem>
#include <fstream>
#include <sstream>
#include <string>

#include "db/store.hpp"
#include "rig/campaign/sim_session.hpp"
#include "sequences/sequence_parser.hpp"

namespace {

namespace campaign = imurig::campaign;
namespace db = imurig::db;
namespace seq = imurig::seq;

void BM_Table4CampaignOnTheSimulatedRig(benchmark::State& state) {
  const auto path = seq::shipped_sequences_dir() / "table4.toml";
  std::ifstream in(path);
  std::stringstream text;
  text << in.rdbuf();
  const seq::Campaign c = seq::parse_campaign_file(path);
  const auto dir = std::filesystem::temp_directory_path() /
                   ("imurig_bench_campaign_" + std::to_string(::getpid()));
  campaign::EngineStageTimes sum;
  double db_bytes = 0.0;
  int complete = 0;
  for (auto _ : state) {
    state.PauseTiming();
    std::filesystem::remove_all(dir);
    std::filesystem::create_directories(dir);
    state.ResumeTiming();
    db::Store store(dir / "rig.db");
    campaign::SimSessionConfig sim;
    sim.storage_dir = dir / "sd";
    campaign::SimSession session(sim);
    campaign::EngineConfig config = session.engine_config();
    config.analysis.pipeline.threads = static_cast<unsigned>(state.range(0));
    auto engine = session.make_engine(store, config);
    const auto out = engine->run(c, text.str(), path.string());
    complete += out.runs_complete;
    sum.record_s += out.times.record_s;
    sum.store_recording_s += out.times.store_recording_s;
    sum.truth_s += out.times.truth_s;
    sum.analysis_s += out.times.analysis_s;
    state.PauseTiming();
    store.database().exec("PRAGMA wal_checkpoint(TRUNCATE)");
    db_bytes = static_cast<double>(std::filesystem::file_size(dir / "rig.db"));
    state.ResumeTiming();
  }
  const double n = static_cast<double>(state.iterations());
  state.counters["runs_complete"] = complete / n;
  state.counters["record_s"] = sum.record_s / n;
  state.counters["store_recording_s"] = sum.store_recording_s / n;
  state.counters["truth_s"] = sum.truth_s / n;
  state.counters["analysis_s"] = sum.analysis_s / n;
  state.counters["db_MB"] = db_bytes / 1e6;
  std::filesystem::remove_all(dir);
}
BENCHMARK(BM_Table4CampaignOnTheSimulatedRig)
    ->Arg(1)
    ->Arg(2)
    ->ArgName("threads")
    ->Unit(benchmark::kSecond)
    ->Iterations(1);

}  // namespace
