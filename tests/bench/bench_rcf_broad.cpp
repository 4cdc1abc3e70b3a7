// Per-sample cost of `rcf` on a real recording: BROAD trial 07 (fast rotation, 286 Hz, every
// sensor on every row, tests/data/broad), gyro + accelerometer + magnetometer update per sample,
// the way VQF's figure is measured (one update per sample, no replay driver). The label carries the
// machine's load average (/proc/loadavg) at the end of the run: the machine is shared.
#include <benchmark/benchmark.h>

#include <fstream>
#include <string>

#include "estimators/rcf.hpp"
#include "rig/io/recording_csv.hpp"

namespace {

using namespace imurig;

const ImuRecording& broad_trial_07() {
  static const ImuRecording rec =
      io::read_recording_csv(std::string(IMURIG_BROAD_DIR) + "/07_undisturbed_fast_rotation_B.csv");
  return rec;
}

std::string rcf_bench_load_average() {
  std::ifstream in("/proc/loadavg");
  std::string one, five, fifteen;
  in >> one >> five >> fifteen;
  return "loadavg " + one + " " + five + " " + fifteen;
}

void BM_RcfPerSampleBroad07(benchmark::State& state) {
  const ImuRecording& rec = broad_trial_07();
  est::RcfParams p;
  p.gyro_range_rad_s = 100.0;
  est::Rcf filter(p);
  const std::size_t n = rec.gyr.size();
  const double dt = ns_to_s(rec.gyr[1].t_ns - rec.gyr[0].t_ns);
  for (auto _ : state) {
    filter.reset(Quat::Identity(), Vec3::Zero());
    for (std::size_t i = 0; i < n; ++i) {
      filter.update_gyr(rec.gyr[i].v, dt);
      filter.update_acc(rec.acc[i].v);
      filter.update_mag(rec.mag[i].v);
    }
    benchmark::DoNotOptimize(filter.attitude());
  }
  state.SetItemsProcessed(static_cast<std::int64_t>(state.iterations() * n));
  // Seconds per sample (rate inverted), shown with an SI prefix: 330n is 0.33 µs.
  state.counters["s_per_sample"] =
      benchmark::Counter(static_cast<double>(state.iterations()) * static_cast<double>(n),
                         benchmark::Counter::kIsRate | benchmark::Counter::kInvert);
  state.SetLabel(rcf_bench_load_average());
}
BENCHMARK(BM_RcfPerSampleBroad07)->Unit(benchmark::kMillisecond);

}  // namespace
