#include "estimators/mahony.hpp"

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <limits>
#include <stdexcept>
#include <string>

#include "estimators/quaternion.hpp"
#include "estimators/sensor_noise.hpp"
#include "rig/sim/normal.hpp"

namespace imurig::est {
namespace {

// A minimal deterministic sensor model, enough for these tests (the full simulator lives in
// rig/sim): constant true body rate, paper white noise, constant gyro bias, register rounding.
// Gyro and accelerometer at 100 Hz, magnetometer at 40 Hz, on a 5 ms grid; like the replay
// driver, the gyro propagation is sub-stepped up to every accelerometer and magnetometer time.
struct Scenario {
  Quat q0_true = from_euler_zyx(0.4, 0.0, kPi);  // chip up on the table: roll 180° in NED
  Vec3 body_rate = Vec3::Zero();                 // true body rate, rad/s, constant
  Vec3 gyro_bias = Vec3::Zero();                 // true gyro bias, rad/s
  double duration_s = 30.0;
  double acc_noise_scale = 1.0;  // × the paper's accelerometer white noise
  double mag_sigma_uT = 0.3;
  double mag_stop_s = std::numeric_limits<double>::infinity();  // no magnetometer after this
  std::uint64_t seed = 1;
};

const Vec3 kB0(5.0, 8.0, 18.5);

double round_lsb(double v, double lsb) {
  return std::round(v / lsb) * lsb;
}
Vec3 round_lsb(const Vec3& v, double lsb) {
  return {round_lsb(v.x(), lsb), round_lsb(v.y(), lsb), round_lsb(v.z(), lsb)};
}

Vec3 noise(sim::NormalGenerator& rng, const Vec3& sigma) {
  return {sigma.x() * rng.standard_normal(), sigma.y() * rng.standard_normal(),
          sigma.z() * rng.standard_normal()};
}

Quat truth_at(const Scenario& s, double t) {
  return s.q0_true * quat_exp(s.body_rate * t);
}

// Runs the scenario through `f`, calling observe(t, q_true) after the updates of each 5 ms tick.
template <class Observer>
void run(const Scenario& s, MahonyFilter& f, Observer&& observe) {
  sim::NormalGenerator rng(s.seed);
  const NoiseDensities n = paper_noise();
  const Vec3 gyr_sigma = n.gyro_white / std::sqrt(kImuSamplePeriodS);
  const Vec3 acc_sigma = s.acc_noise_scale * n.acc_white / std::sqrt(kImuSamplePeriodS);
  const Vec3 mag_sigma = Vec3::Constant(s.mag_sigma_uT);
  constexpr double kTick = 0.005;
  const long ticks = std::lround(s.duration_s / kTick);
  Vec3 gyr_held = Vec3::Zero();
  for (long k = 0; k <= ticks; ++k) {
    const double t = static_cast<double>(k) * kTick;
    if (k > 0) f.update_gyr(gyr_held, kTick);
    const Quat q_true = truth_at(s, t);
    const Mat3 r_bw = q_true.conjugate().toRotationMatrix();
    if (k % 2 == 0) {
      gyr_held = round_lsb(s.body_rate + s.gyro_bias + noise(rng, gyr_sigma), kGyroLsbRadS);
      f.update_acc(round_lsb(-r_bw * gravity_world() + noise(rng, acc_sigma), kAccLsbMps2));
    }
    if (k % 5 == 0 && t < s.mag_stop_s) {
      f.update_mag(round_lsb(r_bw * kB0 + noise(rng, mag_sigma), kMagLsbUt));
    }
    observe(t, q_true);
  }
}

double error_deg(const MahonyFilter& f, const Quat& q_true) {
  return attitude_angle(f.attitude(), q_true) * kRadToDeg;
}

// Heading / inclination split of e = q_est ⊗ q_true⁻¹ (docs/estimators.md, "Metrics").
double heading_error_deg(const Quat& q_est, const Quat& q_true) {
  const Quat e = q_est * q_true.conjugate();
  return 2.0 * std::atan2(std::abs(e.z()), std::abs(e.w())) * kRadToDeg;
}
double inclination_error_deg(const Quat& q_est, const Quat& q_true) {
  const Quat e = q_est * q_true.conjugate();
  return 2.0 * std::acos(std::min(1.0, std::sqrt(e.w() * e.w() + e.z() * e.z()))) * kRadToDeg;
}

void record(const char* key, double value) {
  ::testing::Test::RecordProperty(key, std::to_string(value));
}

void expect_sane(const MahonyFilter& f) {
  EXPECT_TRUE(is_unit(f.attitude(), 1e-12));
  EXPECT_TRUE(f.gyro_bias().allFinite());
}

class MahonyVariants : public ::testing::TestWithParam<MahonyVariant> {};

std::string variant_name(const ::testing::TestParamInfo<MahonyVariant>& p) {
  return p.param == MahonyVariant::kDirect ? "Dcf" : "Pcf";
}

INSTANTIATE_TEST_SUITE_P(Mahony, MahonyVariants,
                         ::testing::Values(MahonyVariant::kDirect, MahonyVariant::kPassive),
                         variant_name);

// "Converged" is judged against the noise floor: with the paper's noise q_m's heading alone is
// ≈ 2° noisy per sample (0.3 µT on the 9.4 µT horizontal field, plus tilt noise coupled through
// the steep field), which the filter averages down to ≈ 0.4° RMS with single excursions to ≈ 1.4°.
void check_convergence_at_rest(MahonyVariant variant, double initial_error_deg) {
  Scenario s;
  s.duration_s = 40.0;
  MahonyFilter f(variant);
  const Vec3 axis = Vec3(1.0, -2.0, 0.5).normalized();
  f.reset(s.q0_true * quat_exp(initial_error_deg * kDegToRad * axis), Vec3::Zero());
  double sum_sq = 0.0;
  long count = 0;
  double worst = 0.0;
  run(s, f, [&](double t, const Quat& q_true) {
    if (t < 30.0) return;
    const double e = error_deg(f, q_true);
    sum_sq += e * e;
    ++count;
    worst = std::max(worst, e);
  });
  const double rms = std::sqrt(sum_sq / static_cast<double>(count));
  record("rms_error_30_to_40s_deg", rms);
  record("worst_error_30_to_40s_deg", worst);
  EXPECT_LT(rms, 1.0);
  EXPECT_LT(worst, 2.0);
  expect_sane(f);
}

TEST_P(MahonyVariants, ConvergesFrom30DegreesAtRest) {
  check_convergence_at_rest(GetParam(), 30.0);
}

TEST_P(MahonyVariants, ConvergesFrom179_9DegreesAtRest) {
  check_convergence_at_rest(GetParam(), 179.9);
}

// After 60 s the bias error is the transient's remainder (0.52 °/s · e^(−60 s · 0.057/s) ≈ 0.02 °/s
// on the slow closed-loop pole of s² + k_p s + k_I) plus estimation noise, mostly on the heading
// axis (body z, chip up) from q_m's ≈ 2° heading noise: ≈ 0.03 °/s per run. So the bound is
// asserted as the RMS over ten seeded runs, with a looser bound on every single run.
TEST_P(MahonyVariants, EstimatesGyroBiasAtRest) {
  double sum_sq = 0.0;
  double worst = 0.0;
  constexpr int kRuns = 10;
  for (int run_index = 0; run_index < kRuns; ++run_index) {
    Scenario s;
    s.gyro_bias = Vec3::Constant(0.3 * kDegToRad);
    s.duration_s = 60.0;
    s.seed = 100 + static_cast<std::uint64_t>(run_index);
    MahonyFilter f(GetParam());
    f.reset(s.q0_true, Vec3::Zero());
    run(s, f, [](double, const Quat&) {});
    const double e = (f.gyro_bias() - s.gyro_bias).norm() * kRadToDeg;
    sum_sq += e * e;
    worst = std::max(worst, e);
  }
  const double rms = std::sqrt(sum_sq / kRuns);
  record("bias_error_rms_dps", rms);
  record("bias_error_worst_dps", worst);
  EXPECT_LT(rms, 0.05);
  EXPECT_LT(worst, 0.1);
}

struct RotationRms {
  double total_deg = 0.0;
  double inclination_deg = 0.0;
};

// RMS errors over a constant rotation about the vertical at `rate_dps`, sensor on the axis (no
// centripetal acceleration), started at the true attitude and bias.
RotationRms rotation_rms(MahonyVariant variant, double rate_dps, const Scenario& base,
                         const MahonyParams& params = {}) {
  Scenario s = base;
  // World rate ψ̇ about NED down; chip up (roll 180°) turns it into −ψ̇ about body z.
  s.body_rate = Vec3(0.0, 0.0, -rate_dps * kDegToRad);
  MahonyFilter f(variant, params);
  f.reset(s.q0_true, Vec3::Zero());
  double total_sq = 0.0;
  double incl_sq = 0.0;
  long count = 0;
  run(s, f, [&](double, const Quat& q_true) {
    const double e = error_deg(f, q_true);
    const double i = inclination_error_deg(f.attitude(), q_true);
    total_sq += e * e;
    incl_sq += i * i;
    ++count;
  });
  expect_sane(f);
  const double n = static_cast<double>(count);
  return {std::sqrt(total_sq / n), std::sqrt(incl_sq / n)};
}

TEST(Mahony, PcfAccurateAt90DegreesPerSecond) {
  Scenario s;
  s.duration_s = 20.0;  // 5 revolutions
  const double rms = rotation_rms(MahonyVariant::kPassive, 90.0, s).total_deg;
  record("pcf_rms_deg", rms);
  EXPECT_LE(rms, 0.5);
}

// Linearised about the truth (right error x, measurement error μ of q_m, rotation rate ω):
//   PCF: ẋ = −ω×x + k_p(μ − x) + b̃        DCF: ẋ = k_p(μ − x) + μ×ω + b̃
// R(q̃) cancels the −ω×x rotation and adds the forcing μ×ω: q_m's tilt noise (μ ⊥ ω) reaches
// the estimate amplified by √(1 + (|ω|/k_p)²), 1.65 at 270 °/s and 1.004 at 18 °/s. Heading
// noise (μ ∥ ω) is unaffected, so the inclination error shows it.
TEST(Mahony, DcfTiltNoiseGrowsWithRateWhenMeasuredAttitudeIsNoisy) {
  Scenario s;
  s.duration_s = 20.0;
  s.acc_noise_scale = 5.0;  // noisy q_m: 5× the paper's accelerometer noise
  MahonyParams p;
  p.acc_sigma_mps2 *= 5.0;  // weights matched to it
  const RotationRms pcf_fast = rotation_rms(MahonyVariant::kPassive, 270.0, s, p);
  const RotationRms dcf_fast = rotation_rms(MahonyVariant::kDirect, 270.0, s, p);
  const RotationRms pcf_slow = rotation_rms(MahonyVariant::kPassive, 18.0, s, p);
  const RotationRms dcf_slow = rotation_rms(MahonyVariant::kDirect, 18.0, s, p);
  record("pcf_270_inclination_rms_deg", pcf_fast.inclination_deg);
  record("dcf_270_inclination_rms_deg", dcf_fast.inclination_deg);
  record("pcf_270_total_rms_deg", pcf_fast.total_deg);
  record("dcf_270_total_rms_deg", dcf_fast.total_deg);
  EXPECT_GT(dcf_fast.inclination_deg, 1.4 * pcf_fast.inclination_deg);
  EXPECT_GT(dcf_fast.total_deg, pcf_fast.total_deg);
  // At 18 °/s the two are the same filter to within noise (the paper's first runs).
  EXPECT_NEAR(dcf_slow.inclination_deg, pcf_slow.inclination_deg, 0.05 * pcf_slow.inclination_deg);
  EXPECT_NEAR(dcf_slow.total_deg, pcf_slow.total_deg, 0.05 * pcf_slow.total_deg);
}

TEST_P(MahonyVariants, WithoutMagnetometerCorrectsTiltOnly) {
  Scenario s;
  s.duration_s = 30.0;
  s.mag_stop_s = 0.0;  // no magnetometer at all
  MahonyFilter f(GetParam());
  // 20° of tilt error and 10° of heading error (world frame: q_est = E ⊗ q_true).
  const Quat e =
      quat_exp(Vec3(0.0, 0.0, 10.0 * kDegToRad)) * quat_exp(Vec3(20.0 * kDegToRad, 0.0, 0.0));
  f.reset(e * s.q0_true, Vec3::Zero());
  double final_incl = 0.0;
  double final_head = 0.0;
  run(s, f, [&](double, const Quat& q_true) {
    final_incl = inclination_error_deg(f.attitude(), q_true);
    final_head = heading_error_deg(f.attitude(), q_true);
  });
  record("inclination_error_deg", final_incl);
  record("heading_error_deg", final_head);
  EXPECT_LT(final_incl, 1.0);
  EXPECT_NEAR(final_head, 10.0, 2.0);  // heading only integrates the gyro
  EXPECT_EQ(f.diagnostics().mag_samples, 0u);
  expect_sane(f);
}

TEST_P(MahonyVariants, FallsBackToTiltOnlyWhenTheMagnetometerStops) {
  Scenario s;
  s.duration_s = 2.0;
  s.mag_stop_s = 1.0;
  MahonyFilter f(GetParam());
  f.reset(s.q0_true, Vec3::Zero());
  double time_since_mag_at_end = 0.0;
  bool tilt_only_seen = false;
  run(s, f, [&](double t, const Quat&) {
    time_since_mag_at_end = f.state().time_since_mag_s;
    if (t > 1.6) {
      // After the timeout every accelerometer sample refreshes the held (tilt-only) correction.
      tilt_only_seen = tilt_only_seen || f.state().correction_age_s < 0.006;
    }
  });
  EXPECT_NEAR(time_since_mag_at_end, 1.0, 0.03);
  EXPECT_TRUE(tilt_only_seen);
  EXPECT_LT(f.state().correction_age_s, 0.011);
}

TEST(Mahony, HeldCorrectionExpiresWithoutMeasurements) {
  MahonyFilter f(MahonyVariant::kPassive);
  f.update_acc(Vec3(0.0, 3.0, -9.0));  // tilted: a non-zero tilt-only correction
  EXPECT_GT(f.correction_rate().norm(), 0.1);
  for (int i = 0; i < 49; ++i) f.update_gyr(Vec3::Zero(), 0.01);
  EXPECT_GT(f.correction_rate().norm(), 0.0);
  for (int i = 0; i < 2; ++i) f.update_gyr(Vec3::Zero(), 0.01);
  EXPECT_EQ(f.correction_rate().norm(), 0.0);  // older than mag_timeout_s: dropped
}

TEST(Mahony, HoldsTheCorrectionBetweenMagnetometerSamples) {
  MahonyFilter f(MahonyVariant::kPassive);
  const Quat q_true = from_euler_zyx(0.3, 0.1, kPi);
  const Mat3 r_bw = q_true.conjugate().toRotationMatrix();
  f.update_acc(-r_bw * gravity_world());
  f.update_mag(r_bw * kB0);
  const Vec3 held = f.correction_rate();
  // ω_c = 2 k_p q̃_w q̃_v with q̃ = q̂⁻¹ ⊗ q_m, q̂ = identity, q_m = q_true.
  EXPECT_LT((held - 2.0 * 3.6 * q_true.w() * q_true.vec()).norm(), 1e-9);
  f.update_gyr(Vec3::Zero(), 0.01);
  f.update_acc(-r_bw * gravity_world());  // stored only: the magnetometer is fresh
  EXPECT_EQ(f.correction_rate(), held);
  // Sign of q_m is irrelevant: 2 q̃_w q̃_v is even in q̃.
  MahonyState st = f.state();
  st.q_err = Quat(-st.q_err.w(), -st.q_err.x(), -st.q_err.y(), -st.q_err.z());
  f.set_state(st);
  EXPECT_LT((f.correction_rate() - held).norm(), 1e-15);
}

TEST(Mahony, FlagsDegenerateInputsAndNeverProducesNaN) {
  const double nan = std::numeric_limits<double>::quiet_NaN();
  const double inf = std::numeric_limits<double>::infinity();
  MahonyFilter f(MahonyVariant::kDirect);
  const Diagnostics& d = f.diagnostics();

  f.update_mag(kB0);  // before any accelerometer sample
  EXPECT_EQ(d.last_flags, kFlagNoAccelerometer);
  EXPECT_EQ(d.rejected_mag, 1u);

  f.update_gyr(Vec3(nan, 0.0, 0.0), 0.01);
  EXPECT_EQ(d.last_flags, kFlagNonFinite);
  f.update_gyr(Vec3::Zero(), 0.0);
  EXPECT_EQ(d.last_flags, kFlagBadTimeStep);
  f.update_gyr(Vec3::Zero(), -0.01);
  EXPECT_EQ(d.last_flags, kFlagBadTimeStep);
  f.update_gyr(Vec3::Zero(), nan);
  EXPECT_EQ(d.last_flags, kFlagBadTimeStep);
  EXPECT_EQ(d.rejected_gyr, 4u);
  EXPECT_EQ(d.gyr_samples, 0u);

  f.update_acc(Vec3(0.0, inf, 0.0));
  EXPECT_EQ(d.last_flags, kFlagNonFinite);
  f.update_acc(Vec3::Zero());
  EXPECT_EQ(d.last_flags, kFlagZeroVector);
  EXPECT_EQ(d.rejected_acc, 2u);
  f.update_acc(Vec3(0.0, 0.0, 9.81));  // chip up, exactly 180° from the identity estimate
  EXPECT_EQ(d.last_flags, 0u);
  EXPECT_EQ(f.correction_rate().norm(), 0.0);  // the antiparallel singular point: no correction

  f.update_mag(Vec3(nan, 1.0, 1.0));
  EXPECT_EQ(d.last_flags, kFlagNonFinite);
  f.update_mag(Vec3::Zero());
  EXPECT_EQ(d.last_flags, kFlagZeroVector);
  f.update_mag(Vec3(0.0, 0.0, 20.0));  // parallel to the accelerometer
  EXPECT_EQ(d.last_flags, kFlagDegenerateVectors);
  f.update_mag(Vec3(0.0, 0.0, -20.0));  // antiparallel
  EXPECT_EQ(d.last_flags, kFlagDegenerateVectors);
  EXPECT_EQ(d.rejected_mag, 5u);
  EXPECT_EQ(d.mag_samples, 0u);

  // Saturation: clipped to the range and still integrated (5° in 10 ms, not 6°).
  f.reset(Quat::Identity(), Vec3::Zero());
  f.update_gyr(Vec3(0.0, 0.0, 600.0 * kDegToRad), 0.01);
  EXPECT_EQ(d.last_flags, kFlagGyroSaturated);
  EXPECT_EQ(d.saturated_gyr, 1u);
  EXPECT_EQ(d.gyr_samples, 1u);
  EXPECT_NEAR(euler_zyx(f.attitude()).x(), 5.0 * kDegToRad, 1e-12);
  f.update_gyr(Vec3(-50.0, 0.0, 0.0), 0.01);  // beyond the range, within what a gyro can read
  EXPECT_NEAR(euler_zyx(f.attitude()).z(), -5.0 * kDegToRad, 1e-9);
  EXPECT_FALSE(d.has(kFlagNonFinite));  // reset cleared the diagnostics
  // Beyond any MEMS gyro (plausibility.hpp) it is no reading at all: rejected, not clipped.
  f.update_gyr(Vec3(-1e300, 0.0, 0.0), 0.01);
  EXPECT_EQ(d.last_flags, kFlagImplausible);
  EXPECT_NEAR(euler_zyx(f.attitude()).z(), -5.0 * kDegToRad, 1e-9);
  expect_sane(f);

  // Reset with garbage keeps a valid state.
  f.reset(Quat(nan, 0.0, 0.0, 0.0), Vec3(inf, 0.0, 0.0));
  EXPECT_TRUE(d.has(kFlagNonFinite));
  expect_sane(f);
}

TEST(Mahony, RejectsOverlongStepsAndBoundsTheBias) {
  MahonyFilter f(MahonyVariant::kPassive);
  f.update_gyr(Vec3(0.1, 0.0, 0.0), 1.5);  // longer than max_dt_s = 1 s
  EXPECT_EQ(f.diagnostics().last_flags, kFlagBadTimeStep);
  EXPECT_EQ(f.attitude().coeffs(), Quat::Identity().coeffs());
  f.update_gyr(Vec3(0.1, 0.0, 0.0), 1.0);
  EXPECT_EQ(f.diagnostics().last_flags, 0u);
  EXPECT_NEAR(euler_zyx(f.attitude()).z(), 0.1, 1e-12);

  MahonyState st = f.state();
  st.gyro_bias = Vec3(100.0, -100.0, 0.5);  // beyond the ±500 °/s range on x and y
  f.set_state(st);
  f.update_gyr(Vec3::Zero(), 0.01);
  EXPECT_EQ(f.gyro_bias(), Vec3(kGyroRangeRadS, -kGyroRangeRadS, 0.5));
}

TEST_P(MahonyVariants, RandomGarbageNeverBreaksTheState) {
  sim::NormalGenerator rng(99);
  MahonyFilter f(GetParam());
  const double specials[] = {std::numeric_limits<double>::quiet_NaN(),
                             std::numeric_limits<double>::infinity(),
                             -std::numeric_limits<double>::infinity(),
                             0.0,
                             1e-300,
                             1e300,
                             -1e-12};
  auto value = [&](double scale) {
    const double u = rng.uniform();
    if (u < 0.1) return specials[static_cast<int>(rng.uniform() * 7.0) % 7];
    return scale * rng.standard_normal();
  };
  for (int i = 0; i < 20000; ++i) {
    const double which = rng.uniform();
    if (which < 0.5) {
      f.update_gyr(Vec3(value(10.0), value(10.0), value(10.0)), value(0.01));
    } else if (which < 0.8) {
      f.update_acc(Vec3(value(10.0), value(10.0), value(10.0)));
    } else {
      f.update_mag(Vec3(value(20.0), value(20.0), value(20.0)));
    }
    ASSERT_TRUE(is_unit(f.attitude(), 1e-12)) << "step " << i;
    ASSERT_TRUE(f.gyro_bias().allFinite()) << "step " << i;
    ASSERT_TRUE(f.correction_rate().allFinite()) << "step " << i;
  }
}

TEST_P(MahonyVariants, StateRoundTripReproducesTheRun) {
  Scenario s;
  s.duration_s = 3.0;
  s.body_rate = Vec3(0.1, -0.2, 0.5);
  MahonyFilter a(GetParam());
  run(s, a, [](double, const Quat&) {});
  MahonyFilter b(GetParam());
  b.set_state(a.state());
  Scenario next = s;
  next.seed = 2;
  run(next, a, [](double, const Quat&) {});
  run(next, b, [](double, const Quat&) {});
  EXPECT_EQ(a.attitude().coeffs(), b.attitude().coeffs());
  EXPECT_EQ(a.gyro_bias(), b.gyro_bias());

  MahonyState bad = a.state();
  bad.q_wb = Quat(0.0, 0.0, 0.0, 0.0);
  EXPECT_THROW(b.set_state(bad), std::invalid_argument);
}

TEST(Mahony, NamesAndParams) {
  EXPECT_EQ(MahonyFilter(MahonyVariant::kDirect).name(), "dcf");
  EXPECT_EQ(MahonyFilter(MahonyVariant::kPassive).name(), "pcf");

  const MahonyParams def;
  EXPECT_EQ(def.kp, 3.6);
  EXPECT_EQ(def.ki, 0.2);
  EXPECT_NEAR(def.acc_sigma_mps2, std::sqrt(0.007 * 0.007 / 0.01 + 0.01 * 0.01 / 12.0), 1e-15);
  EXPECT_NEAR(def.mag_sigma_uT, std::sqrt(0.09 + 1.0 / (256.0 * 12.0)), 1e-15);
  EXPECT_NO_THROW(def.validate());

  auto expect_field_error = [](MahonyParams p, const std::string& field) {
    try {
      p.validate();
      ADD_FAILURE() << "no error for " << field;
    } catch (const std::invalid_argument& e) {
      EXPECT_NE(std::string(e.what()).find(field), std::string::npos) << e.what();
    }
  };
  MahonyParams p;
  p.kp = 0.0;
  expect_field_error(p, "kp");
  p = {};
  p.ki = -1.0;
  expect_field_error(p, "ki");
  p = {};
  p.b0_world_uT = Vec3(0.0, 0.0, 40.0);
  expect_field_error(p, "b0_world_uT");
  p = {};
  p.acc_sigma_mps2 = std::numeric_limits<double>::quiet_NaN();
  expect_field_error(p, "acc_sigma_mps2");
  p = {};
  p.mag_sigma_uT = -0.1;
  expect_field_error(p, "mag_sigma_uT");
  p = {};
  p.gyro_range_rad_s = 0.0;
  expect_field_error(p, "gyro_range_rad_s");
  p = {};
  p.mag_timeout_s = std::numeric_limits<double>::infinity();
  expect_field_error(p, "mag_timeout_s");
  p = {};
  p.max_dt_s = 0.0;
  expect_field_error(p, "max_dt_s");
  p = {};
  p.kp = -1.0;
  EXPECT_THROW(MahonyFilter(MahonyVariant::kPassive, p), std::invalid_argument);

  MahonyParams q;
  ParamBinder binder;
  bind_params(q, binder);
  binder.set("kp", "2.5");
  binder.set("ki", "0.1");
  binder.set("b0", "20,0,45");
  binder.set("acc_sigma", "0.1");
  binder.set("mag_sigma", "0.5");
  binder.set("gyro_range", "34.9");
  binder.set("mag_timeout", "1");
  binder.set("max_dt", "0.2");
  EXPECT_EQ(q.kp, 2.5);
  EXPECT_EQ(q.ki, 0.1);
  EXPECT_EQ(q.b0_world_uT, Vec3(20.0, 0.0, 45.0));
  EXPECT_EQ(q.acc_sigma_mps2, 0.1);
  EXPECT_EQ(q.mag_sigma_uT, 0.5);
  EXPECT_EQ(q.gyro_range_rad_s, 34.9);
  EXPECT_EQ(q.mag_timeout_s, 1.0);
  EXPECT_EQ(q.max_dt_s, 0.2);
  EXPECT_EQ(MahonyFilter(MahonyVariant::kPassive, q).params().kp, 2.5);
}

}  // namespace
}  // namespace imurig::est
