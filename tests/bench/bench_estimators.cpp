// Per-sample cost of every estimator, amortised per 100 Hz gyro/accelerometer sample with the
// magnetometer at 40 Hz, on a simulated 270 °/s turntable run (paper profile, seed 1). The
// replay driver is included, as the pipeline runs it.
#include <benchmark/benchmark.h>

#include <string>

#include "estimators/registry.hpp"
#include "estimators/replay.hpp"
#include "rig/sim/sim_profiles.hpp"
#include "rig/sim/simulated_run.hpp"

namespace {

using imurig::ImuRecording;

// 120 s around the motion of scenario 5 (270 °/s): rest, ramp, cruise.
const ImuRecording& recording() {
  static const ImuRecording rec = [] {
    imurig::sim::SimConfig config = imurig::sim::make_sim_config(imurig::sim::SimProfile::kPaper);
    config.record_s = 120.0;
    config.rest_before_s = 20.0;
    const imurig::sim::Scenario scenario{5, 270.0, 60.0};
    const auto profile = imurig::sim::scenario_profile(scenario, config);
    return imurig::sim::simulate_run(config, profile, 1).recording;
  }();
  return rec;
}

// "per_sample" is CPU seconds per gyro sample (shown with an SI prefix: 184n = 184 ns).
void per_sample_counter(benchmark::State& state, const ImuRecording& rec) {
  state.counters["per_sample"] = benchmark::Counter(
      static_cast<double>(rec.gyr.size()),
      benchmark::Counter::kIsIterationInvariantRate | benchmark::Counter::kInvert);
}

void BM_Estimator(benchmark::State& state, const std::string& name) {
  const ImuRecording& rec = recording();
  const auto estimator = imurig::est::make_estimator(name);
  for (auto _ : state) {
    estimator->reset(imurig::Quat(0.0, 1.0, 0.0, 0.0), imurig::Vec3::Zero());
    auto out = imurig::est::replay(rec, *estimator);
    benchmark::DoNotOptimize(out.data());
  }
  per_sample_counter(state, rec);
}

// Replay overhead alone: the same event merge with an estimator that only counts.
class NullEstimator final : public imurig::est::AttitudeEstimator {
 public:
  std::string_view name() const noexcept override { return "null"; }
  void update_gyr(const imurig::Vec3& g, double dt) noexcept override { sum_ += g.x() * dt; }
  void update_acc(const imurig::Vec3& a) noexcept override { sum_ += a.x(); }
  void update_mag(const imurig::Vec3& m) noexcept override { sum_ += m.x(); }
  imurig::Quat attitude() const noexcept override { return imurig::Quat::Identity(); }
  imurig::Vec3 gyro_bias() const noexcept override { return imurig::Vec3::Constant(sum_); }
  void reset(const imurig::Quat&, const imurig::Vec3&) noexcept override { sum_ = 0.0; }
  const imurig::est::Diagnostics& diagnostics() const noexcept override { return diag_; }

 private:
  double sum_ = 0.0;
  imurig::est::Diagnostics diag_;
};

void BM_ReplayOnly(benchmark::State& state) {
  const ImuRecording& rec = recording();
  NullEstimator estimator;
  for (auto _ : state) {
    auto out = imurig::est::replay(rec, estimator);
    benchmark::DoNotOptimize(out.data());
  }
  per_sample_counter(state, rec);
}

const bool registered = [] {
  for (std::string_view name : imurig::est::estimator_names()) {
    benchmark::RegisterBenchmark(("BM_Estimator/" + std::string(name)).c_str(), BM_Estimator,
                                 std::string(name))
        ->Unit(benchmark::kMillisecond);
  }
  benchmark::RegisterBenchmark("BM_ReplayOnly", BM_ReplayOnly)->Unit(benchmark::kMillisecond);
  return true;
}();

}  // namespace
