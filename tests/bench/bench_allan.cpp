// Allan analysis of the paper's static run: 7 h at 100 Hz, six channels (gyro and accelerometer,
// 15.1 M samples), overlapping ADEV at 10 points per decade (55 τ values up to m = N/4) plus the
// identification of the five terms per channel. Target: ≤ 1 s wall on the 2-core machine
// (docs/noise.md, §6). Run with --benchmark_filter=Allan; report peak memory with /usr/bin/time -v.
#include <benchmark/benchmark.h>

#include <vector>

#include "estimators/allan_deviation.hpp"
#include "estimators/allan_identification.hpp"
#include "estimators/sensor_noise.hpp"
#include "rig/sim/sim_profiles.hpp"
#include "rig/sim/static_record.hpp"

namespace {

using namespace imurig;

const ImuRecording& static_record() {
  static const ImuRecording rec = [] {
    sim::SimConfig config = sim::make_sim_config(sim::SimProfile::kPaper);
    config.imu.mag.enabled = false;
    return sim::simulate_static_record(config, 7.0 * 3600.0, 1);
  }();
  return rec;
}

std::vector<est::AllanSeries> six_channels() {
  const ImuRecording& rec = static_record();
  return {{{}, rec.gyr, 0}, {{}, rec.gyr, 1}, {{}, rec.gyr, 2},
          {{}, rec.acc, 0}, {{}, rec.acc, 1}, {{}, rec.acc, 2}};
}

// The whole analysis: six ADEV curves (threads over channels) and six identifications.
void BM_AllanSixChannels7h(benchmark::State& state) {
  const std::vector<est::AllanSeries> channels = six_channels();
  est::AllanOptions options;
  options.points_per_decade = 10;
  const auto threads = static_cast<unsigned>(state.range(0));
  std::size_t taus = 0;
  for (auto _ : state) {
    const std::vector<est::AllanCurve> curves =
        est::overlapping_allan_batch(channels, kImuSamplePeriodS, options, threads);
    for (const est::AllanCurve& c : curves) {
      benchmark::DoNotOptimize(est::identify_noise_terms(c));
    }
    taus = curves.front().points.size();
  }
  state.counters["samples"] = static_cast<double>(6 * static_record().gyr.size());
  state.counters["taus"] = static_cast<double>(taus);
}
BENCHMARK(BM_AllanSixChannels7h)->Arg(0)->Arg(1)->Unit(benchmark::kMillisecond)->UseRealTime();

// One channel, one thread: the per-channel cost.
void BM_AllanOneChannel7h(benchmark::State& state) {
  const std::vector<est::AllanSeries> channels = six_channels();
  est::AllanOptions options;
  options.points_per_decade = static_cast<int>(state.range(0));
  for (auto _ : state) {
    benchmark::DoNotOptimize(
        est::overlapping_allan_batch(std::span(channels).first(1), kImuSamplePeriodS, options, 1));
  }
}
BENCHMARK(BM_AllanOneChannel7h)->Arg(10)->Arg(20)->Unit(benchmark::kMillisecond)->UseRealTime();

}  // namespace
