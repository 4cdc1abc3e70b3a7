// Cost of simulating one 600 s paper-profile scenario (register samples, decoding, truth).
#include <benchmark/benchmark.h>

#include "rig/sim/sim_profiles.hpp"
#include "rig/sim/simulated_run.hpp"

namespace {

void BM_SimulateScenario(benchmark::State& state) {
  const imurig::sim::SimConfig config =
      imurig::sim::make_sim_config(imurig::sim::SimProfile::kPaper);
  const auto& scenario = imurig::sim::paper_scenarios()[4];
  const auto profile = imurig::sim::scenario_profile(scenario, config);
  for (auto _ : state) {
    auto run = imurig::sim::simulate_run(config, profile, 1);
    benchmark::DoNotOptimize(run.registers.data());
  }
}
BENCHMARK(BM_SimulateScenario)->Unit(benchmark::kMillisecond);

}  // namespace
