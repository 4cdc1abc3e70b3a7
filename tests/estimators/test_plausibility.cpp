// Per-sample plausibility and sample timing (estimators/plausibility.hpp, docs/robustness.md):
// a spike never reaches an estimator's state, no estimator ever outputs NaN, the rest-phase
// statistics ignore spikes, and a long gap re-initialises instead of integrating a held rate.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <limits>
#include <random>
#include <string>
#include <vector>

#include "estimators/initialisation.hpp"
#include "estimators/plausibility.hpp"
#include "estimators/quaternion.hpp"
#include "estimators/registry.hpp"
#include "estimators/replay.hpp"
#include "rig/sim/sim_profiles.hpp"
#include "rig/sim/simulated_run.hpp"

namespace imurig::est {
namespace {

// 20 s of rest, then one revolution at 90 °/s, paper profile, seeded.
const sim::SimulatedRun& clean_spike_run() {
  static const sim::SimConfig config = [] {
    sim::SimConfig c = sim::make_sim_config(sim::SimProfile::kPaper);
    c.record_s = 30.0;
    return c;
  }();
  static const sim::ScriptedProfile profile(
      {sim::ProfilePhase::rest(20.0), sim::ProfilePhase::revolutions_at(kPi / 2, 1.0)},
      config.table_accel_rad_s2);
  static const sim::SimulatedRun run = sim::simulate_run(config, profile, 5);
  return run;
}

// A value no sensor reports: huge, non-finite, or just beyond a bound.
double spike_value(std::mt19937_64& rng, double bound) {
  std::uniform_int_distribution<int> pick(0, 5);
  std::uniform_real_distribution<double> exponent(3.0, 300.0);
  const double sign = (rng() & 1u) != 0 ? 1.0 : -1.0;
  switch (pick(rng)) {
    case 0:
      return std::numeric_limits<double>::quiet_NaN();
    case 1:
      return sign * std::numeric_limits<double>::infinity();
    case 2:
      return sign * bound * 1.0001;
    case 3:
      return sign * std::numeric_limits<double>::max();
    default:
      return sign * std::pow(10.0, exponent(rng));
  }
}

struct SpikedRecording {
  ImuRecording recording;
  std::uint64_t gyr = 0, acc = 0, mag = 0;  // spikes injected per sensor
};

// About 1 % of the samples of each sensor get one axis replaced by a spike (seeded).
SpikedRecording with_spikes(const ImuRecording& clean, std::uint64_t seed) {
  SpikedRecording out;
  out.recording = clean;
  std::mt19937_64 rng(seed);
  std::uniform_int_distribution<int> axis(0, 2);
  auto spike = [&](std::vector<TriadSample>& samples, double bound, std::uint64_t& count) {
    for (std::size_t k = 0; k < samples.size(); ++k) {
      if (rng() % 100 != 0) continue;
      samples[k].v[axis(rng)] = spike_value(rng, bound);
      ++count;
    }
  };
  spike(out.recording.gyr, kMaxPlausibleGyrRadS, out.gyr);
  spike(out.recording.acc, kMaxPlausibleAccMps2, out.acc);
  spike(out.recording.mag, kMaxPlausibleMagUt, out.mag);
  return out;
}

bool spike_output_ok(const Quat& q) {
  return q.coeffs().allFinite() && std::abs(q.norm() - 1.0) < 1e-6;
}

TEST(Plausibility, BoundsArePerAxisAndRejectNonFinite) {
  EXPECT_TRUE(plausible_gyr(Vec3(kMaxPlausibleGyrRadS, -kMaxPlausibleGyrRadS, 0.0)));
  EXPECT_FALSE(plausible_gyr(Vec3(0.0, 0.0, 1e200)));
  EXPECT_FALSE(plausible_gyr(Vec3(0.0, std::numeric_limits<double>::quiet_NaN(), 0.0)));
  EXPECT_FALSE(plausible_acc(Vec3(-std::numeric_limits<double>::infinity(), 0.0, 9.81)));
  EXPECT_TRUE(plausible_acc(Vec3(0.0, 0.0, 1900.0)));  // a ±200 g part at full scale
  EXPECT_FALSE(plausible_acc(Vec3(0.0, 0.0, 2001.0)));
  EXPECT_TRUE(plausible_mag(Vec3(4900.0, 0.0, 0.0)));
  EXPECT_FALSE(plausible_mag(Vec3(0.0, 5001.0, 0.0)));
  // Per axis: three components of 1e200 do not overflow a norm into "plausible" or NaN.
  EXPECT_FALSE(plausible_gyr(Vec3::Constant(1e200)));
}

TEST(Plausibility, ScreeningRemovesAccelerometerAndMagnetometerSpikesAndCountsGyroOnes) {
  SpikedRecording spiked = with_spikes(clean_spike_run().recording, 7);
  ASSERT_GT(spiked.gyr + spiked.acc + spiked.mag, 0u);
  const std::size_t gyr_before = spiked.recording.gyr.size();
  const PlausibilityReport report = screen_recording(spiked.recording);
  EXPECT_EQ(report.gyr.count, spiked.gyr);
  EXPECT_EQ(report.acc.count, spiked.acc);
  EXPECT_EQ(report.mag.count, spiked.mag);
  EXPECT_EQ(spiked.recording.gyr.size(), gyr_before) << "one estimate per gyro sample stays";
  EXPECT_EQ(spiked.recording.acc.size() + spiked.acc, clean_spike_run().recording.acc.size());
  for (const TriadSample& s : spiked.recording.acc) EXPECT_TRUE(plausible_acc(s.v));
  for (const TriadSample& s : spiked.recording.mag) EXPECT_TRUE(plausible_mag(s.v));
}

TEST(Plausibility, TimingGivesTheRateAndTheGaps) {
  ImuRecording rec;
  for (int k = 0; k < 500; ++k) rec.gyr.push_back({k * 10'000'000LL, Vec3::Zero()});
  TimingReport t = check_sample_timing(rec);
  EXPECT_NEAR(t.gyr_rate_hz, 100.0, 1e-9);
  EXPECT_EQ(t.gaps, 0u);
  EXPECT_FALSE(t.rate_too_low());
  rec.gyr.push_back({rec.gyr.back().t_ns + s_to_ns(1e6), Vec3::Zero()});
  t = check_sample_timing(rec);
  EXPECT_EQ(t.gaps, 1u);
  EXPECT_NEAR(t.largest_gap_s, 1e6, 1e-3);

  ImuRecording slow;  // 1 Hz
  for (int k = 0; k < 100; ++k) slow.gyr.push_back({k * 1'000'000'000LL, Vec3::Zero()});
  EXPECT_TRUE(check_sample_timing(slow).rate_too_low());
}

TEST(Plausibility, RestBiasAndMotionDetectionIgnoreSpikes) {
  const ImuRecording& clean = clean_spike_run().recording;
  const InitialState reference = initial_state(clean, InitMode::kAligned, Vec3(5, 8, 18.5), 15.0);
  for (const double spike : {1e3, 1e10, 1e100, 1e200}) {
    ImuRecording rec = clean;
    rec.gyr[500].v.x() = spike;
    rec.gyr[900].v.z() = -spike;
    const InitialState s = initial_state(rec, InitMode::kAligned, Vec3(5, 8, 18.5), 15.0);
    EXPECT_LT((s.gyro_bias_rad_s - reference.gyro_bias_rad_s).norm(), 1e-4) << spike;
    EXPECT_LT(attitude_angle(s.q_wb, reference.q_wb), 1e-9) << spike;
    const std::vector<MotionInterval> motion = detect_motion(rec, 5.0 * kDegToRad, 1.0);
    ASSERT_FALSE(motion.empty()) << spike;
    EXPECT_GT(ns_to_s(motion.front().start_ns - rec.gyr.front().t_ns), 19.0)
        << "spike " << spike << " must not make the rest look like motion";
  }
}

class SpikeProperties : public ::testing::TestWithParam<std::string> {};

// The property: over random spikes (10 seeds), every registered estimator's output stays finite
// and unit norm, and every spike is counted and flagged, never propagated.
TEST_P(SpikeProperties, NoEstimatorEverOutputsNaNUnderRandomSpikes) {
  const ImuRecording& clean = clean_spike_run().recording;
  const InitialState init = initial_state(clean, InitMode::kAligned, Vec3(5, 8, 18.5), 15.0);
  for (std::uint64_t seed = 1; seed <= 10; ++seed) {
    const SpikedRecording spiked = with_spikes(clean, seed);
    auto estimator = make_estimator(GetParam());
    estimator->reset(init.q_wb, init.gyro_bias_rad_s);
    ReplayStatistics stats;
    const std::vector<EstimateSample> out = replay(spiked.recording, *estimator, {}, &stats);
    ASSERT_EQ(out.size(), clean.gyr.size());
    for (const EstimateSample& e : out) {
      ASSERT_TRUE(spike_output_ok(e.q_wb)) << GetParam() << " seed " << seed << " t " << e.t_ns;
      ASSERT_TRUE(e.gyro_bias.allFinite()) << GetParam() << " seed " << seed;
    }
    EXPECT_EQ(stats.implausible_gyr, spiked.gyr);
    EXPECT_EQ(stats.implausible_acc, spiked.acc);
    EXPECT_EQ(stats.implausible_mag, spiked.mag);
    EXPECT_GE(stats.diagnostics.rejected_gyr, spiked.gyr);
    EXPECT_TRUE(stats.diagnostics.has(kFlagImplausible));
  }
}

// Fed directly (no replay driver), each estimator rejects the spike itself.
TEST_P(SpikeProperties, EveryEstimatorRejectsSpikesFedDirectly) {
  auto estimator = make_estimator(GetParam());
  estimator->reset(Quat::Identity(), Vec3::Zero());
  const Vec3 acc(0.0, 0.0, -kGravity);
  const Vec3 mag(5.0, 8.0, 18.5);
  for (int k = 0; k < 200; ++k) {
    estimator->update_gyr(Vec3(0.01, 0.0, 0.0), 0.01);
    estimator->update_acc(acc);
    if (k % 4 == 0) estimator->update_mag(mag);
  }
  const Diagnostics before = estimator->diagnostics();
  estimator->update_gyr(Vec3(1e200, 0.0, 0.0), 0.01);
  EXPECT_TRUE(estimator->diagnostics().last_flags & kFlagImplausible);
  estimator->update_acc(Vec3(0.0, 1e10, 0.0));
  EXPECT_TRUE(estimator->diagnostics().last_flags & kFlagImplausible);
  estimator->update_mag(Vec3(0.0, 0.0, -1e300));
  EXPECT_TRUE(estimator->diagnostics().last_flags & kFlagImplausible);
  const Diagnostics& after = estimator->diagnostics();
  EXPECT_EQ(after.rejected_gyr, before.rejected_gyr + 1);
  EXPECT_EQ(after.rejected_acc, before.rejected_acc + 1);
  EXPECT_EQ(after.rejected_mag, before.rejected_mag + 1);
  EXPECT_TRUE(spike_output_ok(estimator->attitude()));
  EXPECT_TRUE(estimator->gyro_bias().allFinite());
}

// A 10⁶ s gap is not integrated with the held rate: the estimator is re-initialised from the
// accelerometer after it and its output stays finite and close to the truth.
TEST_P(SpikeProperties, AGapBeyondTheLimitReinitialises) {
  ImuRecording rec = clean_spike_run().recording;
  const std::int64_t cut = rec.gyr[1000].t_ns;
  const std::int64_t shift = s_to_ns(1e6);
  for (auto* samples : {&rec.gyr, &rec.acc, &rec.mag}) {
    for (TriadSample& s : *samples) {
      if (s.t_ns >= cut) s.t_ns += shift;
    }
  }
  const InitialState init = initial_state(rec, InitMode::kAligned, Vec3(5, 8, 18.5), 9.0);
  auto estimator = make_estimator(GetParam());
  estimator->reset(init.q_wb, init.gyro_bias_rad_s);
  ReplayStatistics stats;
  const std::vector<EstimateSample> out = replay(rec, *estimator, {}, &stats);
  EXPECT_EQ(stats.gaps, 1u);
  EXPECT_EQ(stats.reinitialisations, 1u);
  EXPECT_TRUE(stats.diagnostics.has(kFlagGap));
  EXPECT_TRUE(stats.diagnostics.has(kFlagReinitialised));
  for (const EstimateSample& e : out) ASSERT_TRUE(spike_output_ok(e.q_wb)) << GetParam();
  // Still at rest 5 s after the gap: the tilt is the truth's.
  const Quat q_after = out[1500].q_wb;
  const Quat q_true = clean_spike_run().truth[1500].q_wb;
  const double tilt =
      std::acos(std::clamp((q_after * Vec3::UnitZ()).dot(q_true * Vec3::UnitZ()), -1.0, 1.0));
  EXPECT_LT(tilt * kRadToDeg, 2.0) << GetParam();
}

std::vector<std::string> spike_test_estimators() {
  std::vector<std::string> names;
  for (std::string_view n : estimator_names()) names.emplace_back(n);
  return names;
}

std::string spike_test_name(const ::testing::TestParamInfo<std::string>& param) {
  std::string s = param.param;
  for (char& c : s) c = (c == '-') ? '_' : c;
  return s;
}

INSTANTIATE_TEST_SUITE_P(AllEstimators, SpikeProperties,
                         ::testing::ValuesIn(spike_test_estimators()), spike_test_name);

}  // namespace
}  // namespace imurig::est
