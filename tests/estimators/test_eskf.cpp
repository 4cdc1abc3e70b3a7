// Behaviour of the three error-state Kalman filters (eskf, eskf-adaptive, eskf-lever) on a small
// inline synthetic turntable: chip-up BNO055 (q_mount = roll 180°) at radius r on a table turning
// about NED down, the paper's noise levels, register rounding, gyro bias with random walk.
// Deliberately independent of the full BNO055 simulator in rig/sim/.
#include <gtest/gtest.h>

#include <Eigen/Eigenvalues>
#include <cmath>
#include <cstdio>
#include <limits>
#include <memory>
#include <stdexcept>
#include <string>

#include "estimators/eskf.hpp"
#include "estimators/eskf_adaptive.hpp"
#include "estimators/eskf_lever.hpp"
#include "estimators/quaternion.hpp"
#include "estimators/sensor_noise.hpp"
#include "rig/sim/normal.hpp"

namespace imurig::est {
namespace {

// ---- inline synthetic generator ------------------------------------------------------------

struct Scenario {
  double rate = 0.0;                 // plateau table rate, rad/s (0: at rest throughout)
  double accel = 180.0 * kDegToRad;  // table acceleration, rad/s²
  double radius = 0.10;              // sensor distance from the axis, m
  double t_start = 5.0;              // rotation starts, s
  double t_plateau = 30.0;           // plateau duration, s
  double duration = 30.0;            // record length, s
  double yaw0 = 0.3;                 // table angle at rest, rad
  Quat q_mount = from_euler_zyx(0.0, 0.0, kPi);  // chip up: roll 180° in NED
  Vec3 bias = Vec3(0.2, -0.3, 0.25) * kDegToRad;
  Vec3 b0 = Vec3(5.0, 8.0, 18.5);  // µT
  std::uint64_t seed = 1;
};

struct Truth {
  double t = 0.0;
  Quat q_wb = Quat::Identity();
  Vec3 bias = Vec3::Zero();
  bool in_motion = false;
};

class Turntable {
 public:
  explicit Turntable(const Scenario& s) : s_(s), t_ramp_(s.rate > 0.0 ? s.rate / s.accel : 0.0) {}

  // Table angle, rate and acceleration at t: trapezoidal rate profile.
  void table(double t, double& angle, double& rate, double& accel) const {
    const double t0 = s_.t_start;
    const double tr = t_ramp_;
    const double tp = s_.t_plateau;
    const double a = s_.accel;
    angle = rate = accel = 0.0;
    if (s_.rate <= 0.0 || t <= t0) return;
    const double ramp_angle = 0.5 * a * tr * tr;
    if (t < t0 + tr) {
      const double u = t - t0;
      angle = 0.5 * a * u * u;
      rate = a * u;
      accel = a;
    } else if (t < t0 + tr + tp) {
      angle = ramp_angle + s_.rate * (t - t0 - tr);
      rate = s_.rate;
    } else if (t < t0 + 2 * tr + tp) {
      const double u = t - t0 - tr - tp;
      angle = ramp_angle + s_.rate * tp + s_.rate * u - 0.5 * a * u * u;
      rate = s_.rate - a * u;
      accel = -a;
    } else {
      angle = 2 * ramp_angle + s_.rate * tp;
    }
  }

  Quat q_wb(double t) const {
    double angle, rate, accel;
    table(t, angle, rate, accel);
    return Quat(Eigen::AngleAxisd(s_.yaw0 + angle, Vec3::UnitZ())) * s_.q_mount;
  }

  double motion_end() const { return s_.t_start + 2 * t_ramp_ + s_.t_plateau; }

 private:
  Scenario s_;
  double t_ramp_;
};

double round_to(double v, double lsb) {
  return std::round(v / lsb) * lsb;
}

// Feeds the estimator like the replay driver (estimators/replay.hpp): gyro 100 Hz, held over the
// next interval; accelerometer 100 Hz; magnetometer 40 Hz (every 25 ms, the gyro sub-stepped up
// to it). observe(truth, est) runs after every gyro time.
template <class Observe>
void run(const Scenario& sc, AttitudeEstimator& est, Observe&& observe) {
  const Turntable table(sc);
  sim::NormalGenerator n_gyr(sim::derive_seed(sc.seed, 1));
  sim::NormalGenerator n_acc(sim::derive_seed(sc.seed, 2));
  sim::NormalGenerator n_mag(sim::derive_seed(sc.seed, 3));
  sim::NormalGenerator n_walk(sim::derive_seed(sc.seed, 4));
  const NoiseDensities noise = paper_noise();
  const double dt = kImuSamplePeriodS;
  const Vec3 sigma_gyr = noise.gyro_white / std::sqrt(dt);
  const Vec3 sigma_acc = noise.acc_white / std::sqrt(dt);
  Vec3 bias = sc.bias;
  constexpr std::int64_t kGyrStep = 10'000'000;
  constexpr std::int64_t kMagStep = 25'000'000;
  const std::int64_t t_end = static_cast<std::int64_t>(std::llround(sc.duration * 1e9));
  std::int64_t t_state = 0;
  std::int64_t next_gyr = 0;
  std::int64_t next_mag = 0;
  Vec3 held = Vec3::Zero();
  bool have_gyr = false;
  const auto mag_sample = [&](const Mat3& r) {
    const Vec3 m = r.transpose() * sc.b0;
    Vec3 out;
    for (int i = 0; i < 3; ++i) {
      out[i] = round_to(m[i] + noise.mag_white_uT * n_mag.standard_normal(), kMagLsbUt);
    }
    return out;
  };
  while (next_gyr <= t_end) {
    const bool mag_first = next_mag < next_gyr;
    const std::int64_t t = mag_first ? next_mag : next_gyr;
    if (have_gyr && t > t_state) est.update_gyr(held, static_cast<double>(t - t_state) * 1e-9);
    t_state = t;
    const double ts = static_cast<double>(t) * 1e-9;
    const Quat q = table.q_wb(ts);
    const Mat3 r = q.toRotationMatrix();
    if (mag_first) {
      est.update_mag(mag_sample(r));
      next_mag += kMagStep;
      continue;
    }
    // Gyro: mean body rate over [t, t + dt] (exact for a fixed axis) + bias + noise, rounded.
    double a0, w0, al0, a1, w1, al1;
    table.table(ts, a0, w0, al0);
    table.table(ts + dt, a1, w1, al1);
    const Vec3 w_body = sc.q_mount.conjugate() * Vec3(0.0, 0.0, (a1 - a0) / dt);
    for (int i = 0; i < 3; ++i) {
      held[i] =
          round_to(w_body[i] + bias[i] + sigma_gyr[i] * n_gyr.standard_normal(), kGyroLsbRadS);
      bias[i] += noise.gyro_bias_walk[i] * std::sqrt(dt) * n_walk.standard_normal();
    }
    have_gyr = true;
    // Accelerometer: f_B = Rᵀ(a_W − g_W), centripetal and tangential a_W of the table.
    const double ang = sc.yaw0 + a0;
    const Vec3 a_world(-w0 * w0 * sc.radius * std::cos(ang) - al0 * sc.radius * std::sin(ang),
                       -w0 * w0 * sc.radius * std::sin(ang) + al0 * sc.radius * std::cos(ang), 0.0);
    const Vec3 f = r.transpose() * (a_world - gravity_world());
    Vec3 acc;
    for (int i = 0; i < 3; ++i) {
      acc[i] = round_to(f[i] + sigma_acc[i] * n_acc.standard_normal(), kAccLsbMps2);
    }
    est.update_acc(acc);
    if (next_mag == next_gyr) {
      est.update_mag(mag_sample(r));
      next_mag += kMagStep;
    }
    observe(Truth{ts, q, bias, w0 > 0.0}, static_cast<const AttitudeEstimator&>(est));
    next_gyr += kGyrStep;
  }
}

// Attitude error split (docs/estimators.md, "Metrics"): e = q_est ⊗ q_true⁻¹ in the world frame.
struct ErrorAngles {
  double total, heading, inclination;
};
ErrorAngles error_angles(const Quat& q_true, const Quat& q_est) {
  const Quat e = q_est * q_true.conjugate();
  return {attitude_angle(q_true, q_est), 2.0 * std::atan2(std::abs(e.z()), std::abs(e.w())),
          2.0 * std::atan2(std::hypot(e.x(), e.y()), std::hypot(e.w(), e.z()))};
}

enum class Kind { kEskf, kAdaptive, kLever };
constexpr Kind kAllKinds[] = {Kind::kEskf, Kind::kAdaptive, Kind::kLever};

std::unique_ptr<AttitudeEstimator> make(Kind k) {
  switch (k) {
    case Kind::kEskf:
      return std::make_unique<Eskf>();
    case Kind::kAdaptive:
      return std::make_unique<EskfAdaptive>();
    case Kind::kLever:
      return std::make_unique<EskfLever>();
  }
  return nullptr;
}

Quat random_attitude(sim::NormalGenerator& rng) {
  const Quat q(rng.standard_normal(), rng.standard_normal(), rng.standard_normal(),
               rng.standard_normal());
  return q.normalized();
}

// ---- convergence ------------------------------------------------------------------------------

TEST(Eskf, ConvergesAtRestFromAnyAttitude) {
  Scenario sc;
  sc.duration = 30.0;
  const Quat q_true = Turntable(sc).q_wb(0.0);
  std::vector<std::pair<std::string, Quat>> starts = {
      {"q0=identity (180 deg)", Quat::Identity()},
      {"179.9 deg about x", q_true * quat_exp(Vec3(179.9 * kDegToRad, 0, 0))},
      {"179.9 deg about y", q_true * quat_exp(Vec3(0, 179.9 * kDegToRad, 0))},
      {"179.9 deg about z", q_true * quat_exp(Vec3(0, 0, 179.9 * kDegToRad))},
  };
  sim::NormalGenerator rng(42);
  for (int i = 0; i < 6; ++i)
    starts.emplace_back("random " + std::to_string(i), random_attitude(rng));

  for (Kind kind : kAllKinds) {
    double worst_settle = 0.0;
    for (const auto& [label, q0] : starts) {
      auto est = make(kind);
      est->reset(q0, Vec3::Zero());
      double last_above = 0.0;
      double final_error = 0.0;
      run(sc, *est, [&](const Truth& tr, const AttitudeEstimator& e) {
        final_error = attitude_angle(tr.q_wb, e.attitude());
        if (final_error > 1.0 * kDegToRad) last_above = tr.t;
        ASSERT_TRUE(is_unit(e.attitude(), 1e-9));
      });
      EXPECT_LT(last_above, 25.0) << est->name() << " from " << label;
      EXPECT_LT(final_error, 1.0 * kDegToRad) << est->name() << " from " << label;
      worst_settle = std::max(worst_settle, last_above);
    }
    std::printf("[ eskf    ] %-13s worst settling (< 1 deg for good) %.2f s over %zu starts\n",
                std::string(make(kind)->name()).c_str(), worst_settle, starts.size());
  }
}

TEST(Eskf, PlainLinearisedFilterFailsFrom180DegreesWithoutItsMechanisms) {
  // The measurement behind the inflation, the re-initialisation and the bias bound (eskf.hpp,
  // eskf_common.hpp): with all three disabled, q0 = identity against a chip-up truth is still far
  // off after 30 s. (With the bias bound alone, eskf ends at 2.3°.)
  Scenario sc;
  sc.duration = 30.0;
  EskfParams pe;
  pe.inflate_nis = std::numeric_limits<double>::infinity();
  pe.reset_angle = 4.0;
  pe.gyro_bias_max = 1e3;
  Eskf eskf(pe);
  EskfAdaptiveParams pa;
  pa.reset_angle = 4.0;
  pa.gyro_bias_max = 1e3;
  EskfAdaptive adaptive(pa);
  for (AttitudeEstimator* est :
       {static_cast<AttitudeEstimator*>(&eskf), static_cast<AttitudeEstimator*>(&adaptive)}) {
    est->reset(Quat::Identity(), Vec3::Zero());
    double error = 0.0;
    run(sc, *est, [&](const Truth& tr, const AttitudeEstimator& e) {
      error = attitude_angle(tr.q_wb, e.attitude());
    });
    EXPECT_GT(error, 5.0 * kDegToRad) << est->name();
    std::printf(
        "[ eskf    ] %-13s without inflation, re-init and bias bound: %.1f deg after 30 s\n",
        std::string(est->name()).c_str(), error * kRadToDeg);
  }
}

TEST(Eskf, MechanismsAreFlagged) {
  Scenario sc;
  sc.duration = 5.0;
  Eskf eskf;
  EskfAdaptive adaptive;
  eskf.reset(Quat::Identity(), Vec3::Zero());
  adaptive.reset(Quat::Identity(), Vec3::Zero());
  run(sc, eskf, [](const Truth&, const AttitudeEstimator&) {});
  run(sc, adaptive, [](const Truth&, const AttitudeEstimator&) {});
  EXPECT_TRUE(eskf.diagnostics().has(kFlagAttitudeInflated));
  EXPECT_TRUE(adaptive.diagnostics().has(kFlagReinitialised));
  EXPECT_FALSE(adaptive.diagnostics().has(kFlagAttitudeInflated));
}

TEST(Eskf, GyroBiasConvergesAtRest) {
  // Bias estimate 0, true bias up to 0.3 °/s per axis, q0 = identity (the paper's start):
  // |b̂ − b| ≤ 0.05 °/s per axis after 60 s.
  const Vec3 biases[] = {Vec3(0.3, -0.3, 0.3), Vec3(-0.3, 0.1, -0.25), Vec3(0.05, 0.3, -0.3)};
  for (Kind kind : kAllKinds) {
    double worst = 0.0;
    for (int i = 0; i < 3; ++i) {
      Scenario sc;
      sc.duration = 60.0;
      sc.bias = biases[i] * kDegToRad;
      sc.seed = 10 + static_cast<std::uint64_t>(i);
      auto est = make(kind);
      est->reset(Quat::Identity(), Vec3::Zero());
      Vec3 true_bias = Vec3::Zero();
      run(sc, *est, [&](const Truth& tr, const AttitudeEstimator&) { true_bias = tr.bias; });
      const double err = (est->gyro_bias() - true_bias).cwiseAbs().maxCoeff() * kRadToDeg;
      EXPECT_LE(err, 0.05) << est->name() << " bias case " << i;
      worst = std::max(worst, err);
    }
    std::printf("[ eskf    ] %-13s worst bias error after 60 s: %.4f deg/s per axis\n",
                std::string(make(kind)->name()).c_str(), worst);
  }
}

// ---- covariance ---------------------------------------------------------------------------------

template <class Filter>
void check_covariance_along_run(const Scenario& sc) {
  Filter f;
  f.reset(Turntable(sc).q_wb(0.0) * quat_exp(Vec3(0.3, -0.2, 0.5)), Vec3::Zero());
  int k = 0;
  double min_eig = std::numeric_limits<double>::infinity();
  run(sc, f, [&](const Truth&, const AttitudeEstimator&) {
    if (k++ % 25 != 0) return;
    const auto& p = f.covariance();
    ASSERT_EQ((p - p.transpose()).cwiseAbs().maxCoeff(), 0.0) << f.name() << " at step " << k;
    using Mat = std::decay_t<decltype(p)>;
    const Eigen::SelfAdjointEigenSolver<Mat> eig(p);
    min_eig = std::min(min_eig, eig.eigenvalues().minCoeff());
    ASSERT_GT(eig.eigenvalues().minCoeff(), 0.0) << f.name() << " at step " << k;
  });
  EXPECT_FALSE(f.diagnostics().has(kFlagCovarianceRepaired)) << f.name();
  EXPECT_GT(min_eig, 0.0);
}

TEST(Eskf, CovarianceStaysSymmetricPositiveDefinite) {
  Scenario sc;
  sc.rate = 270.0 * kDegToRad;
  sc.t_start = 5.0;
  sc.t_plateau = 10.0;
  sc.duration = 22.0;
  check_covariance_along_run<Eskf>(sc);
  check_covariance_along_run<EskfAdaptive>(sc);
  check_covariance_along_run<EskfLever>(sc);
}

TEST(Eskf, AttitudeNeesConsistentAtRest) {
  // Normalised estimation error squared of the local attitude error δθ = Log(q̂⁻¹ q), 3 dof:
  // averaged over 20–40 s of four seeds it should be near 3.
  for (Kind kind : kAllKinds) {
    double sum = 0.0;
    int n = 0;
    for (std::uint64_t seed = 1; seed <= 4; ++seed) {
      Scenario sc;
      sc.duration = 40.0;
      sc.seed = 100 + seed;
      auto est = make(kind);
      est->reset(Turntable(sc).q_wb(0.0), Vec3::Zero());
      run(sc, *est, [&](const Truth& tr, const AttitudeEstimator& e) {
        if (tr.t < 20.0) return;
        const Vec3 d = quat_log(e.attitude().conjugate() * tr.q_wb);
        sum += d.dot(e.attitude_covariance()->ldlt().solve(d));
        ++n;
      });
    }
    const double nees = sum / n;
    std::printf("[ eskf    ] %-13s mean attitude NEES at rest %.2f (3 dof)\n",
                std::string(make(kind)->name()).c_str(), nees);
    EXPECT_GT(nees, 1.0) << make(kind)->name();
    EXPECT_LT(nees, 6.0) << make(kind)->name();
  }
}

// ---- turntable ----------------------------------------------------------------------------------

struct MotionStats {
  double total_rms_deg = 0, heading_rms_deg = 0, inclination_rms_deg = 0;
};

MotionStats motion_rms(const Scenario& sc, AttitudeEstimator& est) {
  const double end = Turntable(sc).motion_end();
  double st = 0, sh = 0, si = 0;
  int n = 0;
  est.reset(Turntable(sc).q_wb(0.0), Vec3::Zero());
  run(sc, est, [&](const Truth& tr, const AttitudeEstimator& e) {
    if (tr.t <= sc.t_start || tr.t >= end) return;
    const ErrorAngles a = error_angles(tr.q_wb, e.attitude());
    st += a.total * a.total;
    sh += a.heading * a.heading;
    si += a.inclination * a.inclination;
    ++n;
  });
  return {std::sqrt(st / n) * kRadToDeg, std::sqrt(sh / n) * kRadToDeg,
          std::sqrt(si / n) * kRadToDeg};
}

TEST(Eskf, TurntableAdaptiveHalvesPlainErrorAndLeverIsAccurate) {
  for (double rate_deg : {180.0, 270.0}) {
    Scenario sc;
    sc.rate = rate_deg * kDegToRad;
    sc.t_start = 5.0;
    sc.t_plateau = 30.0;
    sc.duration = 40.0;
    sc.seed = 7;
    Eskf eskf;
    EskfAdaptive adaptive;
    EskfLever lever;
    const MotionStats e = motion_rms(sc, eskf);
    const MotionStats a = motion_rms(sc, adaptive);
    const MotionStats l = motion_rms(sc, lever);
    std::printf(
        "[ eskf    ] %3.0f deg/s motion RMS total/heading/inclination (deg): eskf "
        "%.3f/%.3f/%.3f adaptive %.3f/%.3f/%.3f lever %.3f/%.3f/%.3f, r = [%.4f %.4f] m\n",
        rate_deg, e.total_rms_deg, e.heading_rms_deg, e.inclination_rms_deg, a.total_rms_deg,
        a.heading_rms_deg, a.inclination_rms_deg, l.total_rms_deg, l.heading_rms_deg,
        l.inclination_rms_deg, lever.lever_arm().x(), lever.lever_arm().y());
    EXPECT_LE(a.total_rms_deg, 0.5 * e.total_rms_deg) << rate_deg;
    EXPECT_LE(l.inclination_rms_deg, 0.5) << rate_deg;
    // Chip up, the sensor at +x of the table axis is at +x in the body frame too; r_z lies along
    // the rotation axis and is unobservable (it keeps its prior).
    EXPECT_NEAR(lever.lever_arm().x(), sc.radius, 0.003) << rate_deg;
    EXPECT_NEAR(lever.lever_arm().y(), 0.0, 0.003) << rate_deg;
    EXPECT_TRUE(adaptive.diagnostics().has(kFlagAccDeweighted));
  }
}

TEST(Eskf, LeverArmStaysAtPriorAtRest) {
  Scenario sc;
  sc.duration = 20.0;
  EskfLever lever;
  lever.reset(Turntable(sc).q_wb(0.0), Vec3::Zero());
  run(sc, lever, [](const Truth&, const AttitudeEstimator&) {});
  EXPECT_LT(lever.lever_arm().norm(), 0.02);
  EXPECT_GT(std::sqrt(lever.lever_arm_covariance().diagonal().minCoeff()), 0.25);
}

TEST(Eskf, HeadingOnlyMagnetometerDoesNotTilt) {
  // A magnetometer sample with a 20° heading error and a wrong dip moves eskf-adaptive's
  // heading, not its inclination.
  Scenario sc;
  sc.duration = 20.0;
  EskfAdaptive f;
  f.reset(Turntable(sc).q_wb(0.0), Vec3::Zero());
  run(sc, f, [](const Truth&, const AttitudeEstimator&) {});
  const Quat before = f.attitude();
  const Vec3 b_disturbed =
      Quat(Eigen::AngleAxisd(20.0 * kDegToRad, Vec3::UnitZ())) * Vec3(9.4, 0.0, 16.5);
  f.update_mag(before.conjugate() * b_disturbed);
  const ErrorAngles change = error_angles(before, f.attitude());
  EXPECT_GT(change.heading, 1e-4);
  EXPECT_LT(change.inclination, 0.01 * change.heading);
}

// ---- hot-path robustness ----------------------------------------------------------------------

template <class Filter>
void check_saturation() {
  Filter f;
  f.reset(Quat::Identity(), Vec3::Zero());
  const double range = f.params().gyro_range;
  const double dt = 0.01;
  Filter clipped_at_range = f;
  clipped_at_range.update_gyr(Vec3(range * (1 - 1e-12), 0.0, 0.0), dt);
  f.update_gyr(Vec3(2.0 * range, 0.1, 0.0), dt);
  EXPECT_TRUE(f.diagnostics().last_flags & kFlagGyroSaturated) << f.name();
  EXPECT_EQ(f.diagnostics().saturated_gyr, 1u);
  EXPECT_EQ(f.diagnostics().gyr_samples, 1u);
  // Clipped to the range: the attitude turned by range·dt about x, not 2·range·dt.
  EXPECT_NEAR(quat_log(f.attitude()).x(), range * dt, 1e-9) << f.name();
  // And the x attitude variance grew by (excess·dt)² more than at the range.
  const double excess = f.params().gyro_saturation_excess;
  const double extra =
      (*f.attitude_covariance())(0, 0) - (*clipped_at_range.attitude_covariance())(0, 0);
  EXPECT_NEAR(extra, excess * excess * dt * dt, 1e-6 * excess * excess * dt * dt) << f.name();
  EXPECT_NEAR((*f.attitude_covariance())(1, 1), (*clipped_at_range.attitude_covariance())(1, 1),
              1e-9);
}

TEST(Eskf, SaturatedGyroIsClippedFlaggedAndInflatesCovariance) {
  check_saturation<Eskf>();
  check_saturation<EskfAdaptive>();
  check_saturation<EskfLever>();
}

template <class Filter>
void check_invalid_inputs() {
  Filter f;
  f.reset(from_euler_zyx(0.1, 0.2, 3.0), Vec3(0.001, 0.002, 0.003));
  f.update_gyr(Vec3(0.01, 0.02, 0.03), 0.01);
  f.update_acc(Vec3(0.1, 0.2, 9.8));
  const auto before = f.state();
  const double nan = std::numeric_limits<double>::quiet_NaN();
  const double inf = std::numeric_limits<double>::infinity();
  struct Case {
    int sensor;  // 0 gyro, 1 acc, 2 mag
    Vec3 v;
    double dt;
    std::uint32_t flag;
  };
  const Case cases[] = {
      {0, Vec3(nan, 0, 0), 0.01, kFlagNonFinite},  {0, Vec3(0, inf, 0), 0.01, kFlagNonFinite},
      {0, Vec3(0.1, 0, 0), 0.0, kFlagBadTimeStep}, {0, Vec3(0.1, 0, 0), -0.01, kFlagBadTimeStep},
      {0, Vec3(0.1, 0, 0), nan, kFlagBadTimeStep}, {1, Vec3(0, 0, nan), 0, kFlagNonFinite},
      {1, Vec3(inf, 0, 0), 0, kFlagNonFinite},     {1, Vec3::Zero(), 0, kFlagZeroVector},
      {2, Vec3(nan, 1, 1), 0, kFlagNonFinite},     {2, Vec3::Zero(), 0, kFlagZeroVector},
  };
  std::uint64_t rejected = 0;
  for (const Case& c : cases) {
    if (c.sensor == 0) f.update_gyr(c.v, c.dt);
    if (c.sensor == 1) f.update_acc(c.v);
    if (c.sensor == 2) f.update_mag(c.v);
    ++rejected;
    EXPECT_TRUE(f.diagnostics().last_flags & c.flag) << f.name();
    const auto after = f.state();
    EXPECT_EQ(after.q_wb.coeffs(), before.q_wb.coeffs()) << f.name();
    EXPECT_EQ(after.gyro_bias, before.gyro_bias) << f.name();
    EXPECT_EQ(after.covariance, before.covariance) << f.name();
    EXPECT_TRUE(f.attitude().coeffs().allFinite());
  }
  const Diagnostics& d = f.diagnostics();
  EXPECT_EQ(d.rejected_gyr + d.rejected_acc + d.rejected_mag, rejected);
  EXPECT_EQ(d.rejected_gyr, 5u);
  EXPECT_EQ(d.rejected_acc, 3u);
}

TEST(Eskf, InvalidInputsAreFlaggedAndIgnored) {
  check_invalid_inputs<Eskf>();
  check_invalid_inputs<EskfAdaptive>();
  check_invalid_inputs<EskfLever>();
}

template <class Filter>
void check_state_round_trip() {
  Scenario sc;
  sc.rate = 90.0 * kDegToRad;
  sc.t_start = 1.0;
  sc.duration = 6.0;
  // Record the inputs once, then replay them in two ways.
  struct Ev {
    int kind;
    Vec3 v;
    double dt;
  };
  struct Recorder final : AttitudeEstimator {
    std::vector<Ev> ev;
    std::string_view name() const noexcept override { return "recorder"; }
    void update_gyr(const Vec3& g, double dt) noexcept override { ev.push_back({0, g, dt}); }
    void update_acc(const Vec3& a) noexcept override { ev.push_back({1, a, 0.0}); }
    void update_mag(const Vec3& m) noexcept override { ev.push_back({2, m, 0.0}); }
    Quat attitude() const noexcept override { return Quat::Identity(); }
    Vec3 gyro_bias() const noexcept override { return Vec3::Zero(); }
    void reset(const Quat&, const Vec3&) noexcept override {}
    const Diagnostics& diagnostics() const noexcept override { return d; }
    Diagnostics d;
  } rec;
  run(sc, rec, [](const Truth&, const AttitudeEstimator&) {});
  const auto feed = [](Filter& f, const std::vector<Ev>& ev, std::size_t from, std::size_t to) {
    for (std::size_t i = from; i < to; ++i) {
      if (ev[i].kind == 0) f.update_gyr(ev[i].v, ev[i].dt);
      if (ev[i].kind == 1) f.update_acc(ev[i].v);
      if (ev[i].kind == 2) f.update_mag(ev[i].v);
    }
  };
  const std::size_t half = rec.ev.size() / 2;
  Filter a;
  a.reset(Quat::Identity(), Vec3::Zero());
  feed(a, rec.ev, 0, half);
  const auto checkpoint = a.state();
  feed(a, rec.ev, half, rec.ev.size());
  Filter b;
  b.set_state(checkpoint);
  feed(b, rec.ev, half, rec.ev.size());
  EXPECT_EQ(a.attitude().coeffs(), b.attitude().coeffs()) << a.name();
  EXPECT_EQ(a.gyro_bias(), b.gyro_bias()) << a.name();
  EXPECT_EQ(a.covariance(), b.covariance()) << a.name();
}

TEST(Eskf, StateCheckpointResumesBitExactly) {
  check_state_round_trip<Eskf>();
  check_state_round_trip<EskfAdaptive>();
  check_state_round_trip<EskfLever>();
}

// ---- parameters ---------------------------------------------------------------------------------

template <class Params>
void expect_invalid(Params p, void (*mutate)(Params&), const std::string& field) {
  mutate(p);
  try {
    p.validate();
    ADD_FAILURE() << "no exception for " << field;
  } catch (const std::invalid_argument& e) {
    EXPECT_NE(std::string(e.what()).find(field), std::string::npos) << e.what();
  }
}

TEST(Eskf, ParamsValidateNamingTheField) {
  expect_invalid<EskfParams>(
      {}, [](EskfParams& p) { p.acc_sigma = -1.0; }, "acc_sigma");
  expect_invalid<EskfParams>(
      {}, [](EskfParams& p) { p.gyro_noise.y() = 0.0; }, "gyro_noise");
  expect_invalid<EskfParams>(
      {}, [](EskfParams& p) { p.b0.setZero(); }, "b0");
  expect_invalid<EskfParams>(
      {}, [](EskfParams& p) { p.inflate_nis = 0.0; }, "inflate_nis");
  expect_invalid<EskfAdaptiveParams>(
      {}, [](EskfAdaptiveParams& p) { p.acc_sigma_max = 0.01; }, "acc_sigma_max");
  expect_invalid<EskfAdaptiveParams>(
      {}, [](EskfAdaptiveParams& p) { p.b0 = Vec3(0, 0, 40); }, "b0");
  expect_invalid<EskfLeverParams>(
      {}, [](EskfLeverParams& p) { p.omega_dot_tau = 0.0; }, "omega_dot_tau");
  expect_invalid<EskfLeverParams>(
      {}, [](EskfLeverParams& p) { p.init_bias_sigma = std::nan(""); }, "init_bias_sigma");
  EskfParams bad;
  bad.mag_sigma = 0.0;
  EXPECT_THROW(Eskf{bad}, std::invalid_argument);
}

TEST(Eskf, DefaultsFollowThePaperNoise) {
  const EskfParams p;
  const double lsb_density_sq = kGyroLsbRadS * kGyroLsbRadS * kImuSamplePeriodS / 12.0;
  EXPECT_NEAR(p.gyro_noise.y(), std::sqrt(std::pow(0.046 * kDegToRad, 2) + lsb_density_sq), 1e-15);
  EXPECT_EQ(p.gyro_bias_walk, paper_noise().gyro_bias_walk);
  EXPECT_NEAR(p.acc_sigma, std::sqrt(0.007 * 0.007 / 0.01 + 1e-4 / 12.0), 1e-15);
  EXPECT_NEAR(p.mag_sigma, std::sqrt(0.09 + kMagLsbUt * kMagLsbUt / 12.0), 1e-15);
  EXPECT_EQ(p.b0, Vec3(5.0, 8.0, 18.5));
  EXPECT_EQ(p.init_attitude_sigma, 1.0);
  EXPECT_NEAR(p.init_bias_sigma, 0.5 * kDegToRad, 1e-18);
  EXPECT_EQ(p.gyro_range, kGyroRangeRadS);
}

TEST(Eskf, BindParamsExposesEveryKey) {
  EskfLeverParams p;
  ParamBinder b;
  bind_params(p, b);
  for (const char* key : {"gyro_noise",
                          "gyro_bias_walk",
                          "acc_sigma",
                          "mag_sigma",
                          "b0",
                          "init_attitude_sigma",
                          "init_bias_sigma",
                          "gyro_range",
                          "gyro_saturation_excess",
                          "reset_rate",
                          "reset_angle",
                          "reset_time",
                          "reset_norm_tol",
                          "acc_deweight_gain",
                          "acc_sigma_max",
                          "acc_deweight_tau",
                          "mag_norm_gate",
                          "lever0",
                          "lever_sigma",
                          "lever_walk",
                          "omega_dot_tau"}) {
    EXPECT_NO_THROW(b.get(key)) << key;
  }
  b.set("gyro_range", "1.5");
  b.set("lever0", "0.1,0,0");
  EXPECT_EQ(p.gyro_range, 1.5);
  EXPECT_EQ(p.lever0, Vec3(0.1, 0.0, 0.0));
  EskfParams pe;
  ParamBinder be;
  bind_params(pe, be);
  be.set("inflate_nis", "30");
  EXPECT_EQ(pe.inflate_nis, 30.0);
  EXPECT_THROW(be.set("lever0", "1,2,3"), std::invalid_argument);
}

TEST(Eskf, NamesAndCovarianceAccessors) {
  EXPECT_EQ(Eskf().name(), "eskf");
  EXPECT_EQ(EskfAdaptive().name(), "eskf-adaptive");
  EXPECT_EQ(EskfLever().name(), "eskf-lever");
  EskfLever l;
  EXPECT_EQ(*l.attitude_covariance(), Mat3::Identity());  // init σ = 1 rad
  EXPECT_NEAR((*l.gyro_bias_covariance())(2, 2), std::pow(0.5 * kDegToRad, 2), 1e-20);
  EXPECT_NEAR(l.lever_arm_covariance()(0, 0), 0.09, 1e-15);
}

}  // namespace
}  // namespace imurig::est
