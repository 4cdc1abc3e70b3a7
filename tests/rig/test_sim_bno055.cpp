#include <gtest/gtest.h>

#include <cmath>
#include <cstring>
#include <stdexcept>
#include <vector>

#include "estimators/sensor_noise.hpp"
#include "firmware-protocol/bno055.hpp"
#include "rig/sim/bno055_model.hpp"
#include "rig/sim/sim_profiles.hpp"
#include "rig/sim/simulated_run.hpp"
#include "tests/rig/sim_test_support.hpp"

namespace imurig::sim {
namespace {

using test::kTableAccel;

Vec3 sample_std(const std::vector<Vec3>& v) {
  Vec3 mean = Vec3::Zero();
  for (const Vec3& x : v) mean += x;
  mean /= static_cast<double>(v.size());
  Vec3 var = Vec3::Zero();
  for (const Vec3& x : v) var += (x - mean).cwiseAbs2();
  return (var / static_cast<double>(v.size() - 1)).cwiseSqrt();
}

// Per-sample white σ from first differences: var(y[k+1] − y[k]) = 2σ² (+ K²Δt of the bias
// walk, below 1e-4 of it here), so the paper profile is tested as configured.
Vec3 white_std_from_differences(const std::vector<TriadSample>& s) {
  std::vector<Vec3> d;
  d.reserve(s.size());
  for (std::size_t i = 1; i < s.size(); ++i) d.push_back(s[i].v - s[i - 1].v);
  return sample_std(d) / std::sqrt(2.0);
}

using test::noise_free;

TEST(SimBno055, StaticRecordReproducesConfiguredWhiteSigma) {
  const SimConfig cfg = make_sim_config(SimProfile::kPaper);
  const ScriptedProfile rest({ProfilePhase::rest(600.0)});
  const SimulatedRun run = simulate_run(cfg, rest, 11);
  ASSERT_EQ(run.recording.gyr.size(), 60000u);
  ASSERT_EQ(run.recording.mag.size(), 24000u);

  const NoiseDensities n = paper_noise();
  const Vec3 gyr_expected = per_sample_sigma(n.gyro_white, 0.01, kGyroLsbRadS);
  const Vec3 acc_expected = per_sample_sigma(n.acc_white, 0.01, kAccLsbMps2);
  const double mag_expected = std::sqrt(0.3 * 0.3 + kMagLsbUt * kMagLsbUt / 12.0);
  const Vec3 gyr = white_std_from_differences(run.recording.gyr);
  const Vec3 acc = white_std_from_differences(run.recording.acc);
  const Vec3 mag = white_std_from_differences(run.recording.mag);
  for (int i = 0; i < 3; ++i) {
    EXPECT_NEAR(gyr[i] / gyr_expected[i], 1.0, 0.03) << "gyro axis " << i;
    EXPECT_NEAR(acc[i] / acc_expected[i], 1.0, 0.03) << "acc axis " << i;
    EXPECT_NEAR(mag[i] / mag_expected, 1.0, 0.03) << "mag axis " << i;
  }
  // The static mean: zero rate, f_B = [0, 0, g] for chip up.
  Vec3 acc_mean = Vec3::Zero();
  for (const TriadSample& s : run.recording.acc) acc_mean += s.v;
  acc_mean /= static_cast<double>(run.recording.acc.size());
  EXPECT_LT((acc_mean - Vec3(0.0, 0.0, kGravity)).norm(), 1e-3);
}

TEST(SimBno055, RegisterRoundingGivesMultiplesOfTheLsb) {
  const SimConfig cfg = make_sim_config(SimProfile::kRealistic);
  const ScriptedProfile p({ProfilePhase::rest(2.0), ProfilePhase::rotate_for(kPi, 8.0)},
                          kTableAccel);
  SimConfig c = cfg;
  c.record_s = 12.0;
  const SimulatedRun run = simulate_run(c, p, 5);
  auto check = [](const std::vector<TriadSample>& v, double lsb) {
    ASSERT_FALSE(v.empty());
    for (const TriadSample& s : v) {
      for (int i = 0; i < 3; ++i) {
        const double q = s.v[i] / lsb;
        ASSERT_NEAR(q, std::round(q), 1e-9) << s.t_ns;
      }
    }
  };
  check(run.recording.gyr, kGyroLsbRadS);
  check(run.recording.acc, kAccLsbMps2);
  check(run.recording.mag, kMagLsbUt);
}

TEST(SimBno055, SaturatesAtRange) {
  Bno055Config cfg;  // the paper sensor
  cfg.gyro.white_density.setZero();
  cfg.gyro.bias_walk_density.setZero();
  cfg.acc.white_density.setZero();
  cfg.mag.white_sigma_uT = 0.0;
  Bno055Model model(cfg, 1);
  const auto g = model.sample_gyro(Vec3(600.0, -600.0, 100.0) * kDegToRad);
  EXPECT_EQ(g[0], 8000);  // ±500 °/s × 16 LSB
  EXPECT_EQ(g[1], -8000);
  EXPECT_EQ(g[2], 1600);
  const auto a = model.sample_acc(Vec3(50.0, -50.0, 9.81));
  EXPECT_EQ(a[0], 3923);  // 4 g = 39.2266 m/s², rounded to the count
  EXPECT_EQ(a[1], -3923);
  EXPECT_EQ(a[2], 981);
  const auto m = model.sample_mag(Vec3(2000.0, -5.0, 3000.0));
  EXPECT_EQ(m[0], 20800);  // 1300 µT × 16
  EXPECT_EQ(m[1], -80);
  EXPECT_EQ(m[2], 32767);  // 2500 µT does not fit int16 at 16 LSB/µT: the register caps it
}

TEST(SimBno055, ScaleMisalignmentAndTurnOnBiasAreApplied) {
  Bno055Config cfg = make_sim_config(SimProfile::kRealistic).imu;
  cfg.gyro.white_density.setZero();
  cfg.gyro.bias_walk_density.setZero();
  Bno055Model model(cfg, 42);
  const Mat3& e = model.gyro().error_matrix();
  EXPECT_GT((e - Mat3::Identity()).norm(), 1e-3);  // drawn, non-zero
  EXPECT_LT((e - Mat3::Identity()).norm(), 0.15);  // of 1 % magnitude
  const Vec3 omega(1.0, -2.0, 0.5);
  const Vec3 expected = (e * omega + model.gyro().turn_on_bias()) * counts_per_si(SensorKind::kGyr);
  const auto c = model.sample_gyro(omega);
  for (int i = 0; i < 3; ++i) EXPECT_EQ(c[i], fw::bno055::to_counts(expected[i], 8000.0));
}

TEST(SimBno055, TurnOnBiasDrawsHaveConfiguredSpread) {
  Bno055Config cfg;  // the paper sensor
  cfg.gyro.turn_on_bias_sigma = Vec3(0.01, 0.02, 0.03);
  std::vector<Vec3> draws;
  for (std::uint64_t seed = 0; seed < 2000; ++seed) {
    draws.push_back(Bno055Model(cfg, seed).gyro().turn_on_bias());
  }
  const Vec3 s = sample_std(draws);
  for (int i = 0; i < 3; ++i) EXPECT_NEAR(s[i] / cfg.gyro.turn_on_bias_sigma[i], 1.0, 0.06);
}

TEST(SimBno055, BiasRandomWalkStepsHaveConfiguredSize) {
  const SimConfig cfg = make_sim_config(SimProfile::kPaper);
  const ScriptedProfile rest({ProfilePhase::rest(600.0)});
  const SimulatedRun run = simulate_run(cfg, rest, 3);
  std::vector<Vec3> steps;
  for (std::size_t i = 1; i < run.truth.size(); ++i)
    steps.push_back(run.truth[i].gyro_bias_b - run.truth[i - 1].gyro_bias_b);
  const Vec3 expected = paper_noise().gyro_bias_walk * std::sqrt(0.01);
  const Vec3 s = sample_std(steps);
  for (int i = 0; i < 3; ++i) EXPECT_NEAR(s[i] / expected[i], 1.0, 0.02) << i;
  EXPECT_EQ(run.truth.front().gyro_bias_b, Vec3::Zero());  // zero turn-on bias in `paper`
  EXPECT_EQ(run.truth.back().acc_bias_b, Vec3::Zero());    // no acc bias walk in `paper`
}

TEST(SimBno055, GaussMarkovBiasIsStationaryWithConfiguredSigma) {
  Bno055Config cfg;  // the paper sensor
  cfg.gyro.white_density.setZero();
  cfg.gyro.bias_walk_density.setZero();
  cfg.gyro.bias_instability_sigma = Vec3::Constant(0.002);
  cfg.gyro.bias_instability_tau_s = 1.0;
  Bno055Model model(cfg, 9);
  std::vector<Vec3> b;
  b.reserve(300000);
  for (int k = 0; k < 300000; ++k) {
    b.push_back(model.gyro().bias());
    model.sample_gyro(Vec3::Zero());
  }
  const Vec3 s = sample_std(b);
  for (int i = 0; i < 3; ++i) EXPECT_NEAR(s[i] / 0.002, 1.0, 0.1) << i;
}

TEST(SimBno055, SameSeedIdenticalDifferentSeedDifferent) {
  SimConfig cfg = make_sim_config(SimProfile::kRealistic);
  cfg.record_s = 30.0;
  const ScriptedProfile p({ProfilePhase::rest(5.0), ProfilePhase::rotate_for(kPi, 20.0)},
                          kTableAccel);
  const SimulatedRun a = simulate_run(cfg, p, 1234);
  const SimulatedRun b = simulate_run(cfg, p, 1234);
  const SimulatedRun c = simulate_run(cfg, p, 1235);
  ASSERT_EQ(a.registers.size(), b.registers.size());
  EXPECT_EQ(std::memcmp(a.registers.data(), b.registers.data(),
                        a.registers.size() * sizeof(RegisterSample)),
            0);
  const bool same_size = a.registers.size() == c.registers.size();
  EXPECT_TRUE(!same_size || std::memcmp(a.registers.data(), c.registers.data(),
                                        a.registers.size() * sizeof(RegisterSample)) != 0);
  EXPECT_NE(a.gyro_turn_on_bias, c.gyro_turn_on_bias);
}

TEST(SimBno055, AddingASourceDoesNotShiftTheOthers) {
  SimConfig base = make_sim_config(SimProfile::kPaper);
  base.record_s = 20.0;
  SimConfig more = base;
  more.imu.gyro.bias_instability_sigma = Vec3::Constant(0.001);
  more.imu.acc.bias_walk_density = Vec3::Constant(1e-3);
  const ScriptedProfile p({ProfilePhase::rest(2.0), ProfilePhase::rotate_for(1.0, 15.0)},
                          kTableAccel);
  const SimulatedRun a = simulate_run(base, p, 77);
  const SimulatedRun b = simulate_run(more, p, 77);
  ASSERT_EQ(a.registers.size(), b.registers.size());
  std::size_t gyr_diff = 0, acc_diff = 0, mag_diff = 0;
  for (std::size_t i = 0; i < a.registers.size(); ++i) {
    ASSERT_EQ(a.registers[i].sensor, b.registers[i].sensor);
    const bool d = a.registers[i].counts != b.registers[i].counts;
    switch (a.registers[i].sensor) {
      case SensorKind::kGyr:
        gyr_diff += d;
        break;
      case SensorKind::kAcc:
        acc_diff += d;
        break;
      case SensorKind::kMag:
        mag_diff += d;
        break;
    }
  }
  EXPECT_GT(gyr_diff, 100u);  // the new gyro source changes the gyro ...
  EXPECT_GT(acc_diff, 100u);  // ... and the acc walk the acc ...
  EXPECT_EQ(mag_diff, 0u);    // ... but no other stream moved
  // The gyro's white noise stream is unchanged: the counts differ only by the added bias.
  for (std::size_t i = 0, k = 0; i < a.registers.size(); ++i) {
    if (a.registers[i].sensor != SensorKind::kGyr) continue;
    const Vec3 extra = b.truth[k++].gyro_bias_b * counts_per_si(SensorKind::kGyr);
    for (int j = 0; j < 3; ++j) {
      ASSERT_LE(std::abs(a.registers[i].counts[j] - b.registers[i].counts[j]),
                std::abs(extra[j]) + 1.0);
    }
  }
}

// Realistic magnetometer: a 25 Hz chip read at 40 Hz records each new sample once, stamped on
// the 40 Hz read grid.
TEST(SimBno055, RealisticMagnetometerRecordsChipRateOnReadGrid) {
  SimConfig cfg = make_sim_config(SimProfile::kRealistic);
  cfg.record_s = 100.0;
  const ScriptedProfile p({ProfilePhase::rest(10.0), ProfilePhase::rotate_for(kPi, 80.0)},
                          kTableAccel);
  const SimulatedRun run = simulate_run(cfg, p, 8);
  const auto& mag = run.recording.mag;
  const double expected = 100.0 * 25.0 * (1.0 + 1000e-6) * (1.0 - 30e-6);
  EXPECT_NEAR(static_cast<double>(mag.size()), expected, 1.5);
  for (std::size_t i = 0; i < mag.size(); ++i) {
    ASSERT_EQ(mag[i].t_ns % 25'000'000, 0) << i;
    if (i > 0) {
      const std::int64_t d = mag[i].t_ns - mag[i - 1].t_ns;
      ASSERT_TRUE(d == 25'000'000 || d == 50'000'000) << i << ": " << d;
    }
  }
}

// Signed angle from a to b in the sensor x-y plane (the table plane for chip up).
double planar_angle(const Vec3& a, const Vec3& b) {
  return std::atan2(a.x() * b.y() - a.y() * b.x(), a.x() * b.x() + a.y() * b.y());
}

TEST(SimBno055, MagnetometerDelayShiftsThePhase) {
  SimConfig cfg = noise_free(make_sim_config(SimProfile::kPaper));
  cfg.imu.mag.timing = MagTiming::kChipClock;
  cfg.imu.mag.chip_clock = DeviceClock{0.0, 0.0071};
  cfg.record_s = 30.0;
  const double rate = kPi;  // 180 °/s
  const ScriptedProfile p({ProfilePhase::rest(2.0), ProfilePhase::rotate_for(rate, 26.0)},
                          kTableAccel);
  SimConfig delayed = cfg;
  delayed.imu.mag.delay_s = 0.020;
  const SimulatedRun a = simulate_run(cfg, p, 1);
  const SimulatedRun b = simulate_run(delayed, p, 1);
  ASSERT_EQ(a.recording.mag.size(), b.recording.mag.size());

  double lag_a = 0.0, lag_b = 0.0, min_lag_a = 1.0, max_lag_a = -1.0;
  int n = 0;
  for (std::size_t i = 0; i < a.recording.mag.size(); ++i) {
    const std::int64_t t = a.recording.mag[i].t_ns;
    ASSERT_EQ(t, b.recording.mag[i].t_ns);                  // the delay changes values, not timing
    if (t < 4'000'000'000 || t > 26'000'000'000) continue;  // cruise only
    // The field turns in the sensor frame at the table rate; a stale sample lags behind the
    // field at its stamp by (stamp − sample time), which we read off as an angle / rate.
    const Vec3 now = a.truth_at_module(t).field_b_uT;
    // (Chip up: the body turns at −rate about sensor z, so the field turns at +rate.)
    const double la = planar_angle(a.recording.mag[i].v, now) / rate;
    const double lb = planar_angle(b.recording.mag[i].v, now) / rate;
    lag_a += la;
    lag_b += lb;
    min_lag_a = std::min(min_lag_a, la);
    max_lag_a = std::max(max_lag_a, la);
    ++n;
  }
  ASSERT_GT(n, 500);
  lag_a /= n;
  lag_b /= n;
  // Without delay the lag is the read latency, uniform in [0, 25 ms) up to rounding.
  EXPECT_GT(min_lag_a, -0.0015);
  EXPECT_LT(max_lag_a, 0.0265);
  EXPECT_NEAR(lag_a, 0.0125, 0.002);
  EXPECT_NEAR(lag_b - lag_a, 0.020, 0.0003);
}

TEST(SimBno055, DecodeUsesRegisterScaling) {
  const std::vector<RegisterSample> regs{{10, SensorKind::kAcc, {981, -1, 0}},
                                         {10, SensorKind::kMag, {16, -32, 296}},
                                         {10, SensorKind::kGyr, {16, 0, -8000}}};
  const ImuRecording rec = decode_registers(regs);
  ASSERT_EQ(rec.acc.size(), 1u);
  ASSERT_EQ(rec.mag.size(), 1u);
  ASSERT_EQ(rec.gyr.size(), 1u);
  EXPECT_EQ(rec.acc[0].t_ns, 10);
  EXPECT_NEAR(rec.acc[0].v.x(), 9.81, 1e-15);
  EXPECT_NEAR(rec.acc[0].v.y(), -0.01, 1e-15);
  EXPECT_NEAR(rec.mag[0].v.z(), 18.5, 1e-15);
  EXPECT_NEAR(rec.gyr[0].v.x(), 1.0 * kDegToRad, 1e-15);
  EXPECT_NEAR(rec.gyr[0].v.z(), -500.0 * kDegToRad, 1e-13);
}

TEST(SimBno055, InvalidConfigThrowsNamingTheField) {
  Bno055Config cfg;  // the paper sensor
  cfg.mag.delay_s = -0.01;
  try {
    Bno055Model model(cfg, 1);
    FAIL() << "expected a throw";
  } catch (const std::invalid_argument& e) {
    EXPECT_NE(std::string(e.what()).find("mag.delay_s"), std::string::npos) << e.what();
  }
  cfg = Bno055Config{};
  cfg.acc.range = Vec3(39.0, 0.0, 39.0);
  EXPECT_THROW(Bno055Model(cfg, 1), std::invalid_argument);
  cfg = Bno055Config{};
  cfg.imu_period_ns = 0;
  EXPECT_THROW(Bno055Model(cfg, 1), std::invalid_argument);
}

}  // namespace
}  // namespace imurig::sim
