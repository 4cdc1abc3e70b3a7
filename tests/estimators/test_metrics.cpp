#include "estimators/metrics.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <stdexcept>
#include <vector>

#include "estimators/quaternion.hpp"

namespace imurig::est {
namespace {

constexpr std::int64_t kMs = 1'000'000;

Quat world_rotation(const Vec3& axis, double angle_rad) {
  return Quat(Eigen::AngleAxisd(angle_rad, axis.normalized()));
}

// A turntable truth: chip up (roll π) with a small pitch, yaw turning at `rate` from 100 s to
// 200 s; samples at 10 Hz from t0.
std::vector<TruthSample> turntable_truth(std::int64_t t0_ns = 0, double duration_s = 300.0) {
  std::vector<TruthSample> truth;
  const double rate = 36.0 * kDegToRad;
  for (int k = 0; k <= static_cast<int>(duration_s * 10); ++k) {
    const double t = 0.1 * k;
    const bool moving = t > 100.0 && t <= 200.0;
    const double yaw = rate * std::clamp(t - 100.0, 0.0, 100.0);
    TruthSample s;
    s.t_ns = t0_ns + k * 100 * kMs;
    s.q_wb = from_euler_zyx(yaw, 2.0 * kDegToRad, kPi);
    s.table_rate_rad_s = moving ? rate : 0.0;
    s.gyro_bias_rad_s = Vec3(0.01, -0.02, 0.005);
    truth.push_back(s);
  }
  return truth;
}

// Estimates equal to the truth with a world-frame error rotation applied: q_est = e ⊗ q_true.
std::vector<EstimateSample> with_world_error(const std::vector<TruthSample>& truth,
                                             const Quat& error) {
  std::vector<EstimateSample> est;
  for (const TruthSample& s : truth) {
    EstimateSample e;
    e.t_ns = s.t_ns;
    e.q_wb = error * s.q_wb;
    e.gyro_bias = *s.gyro_bias_rad_s;
    est.push_back(e);
  }
  return est;
}

TEST(Metrics, ConstantYawOffsetIsPureHeading) {
  const std::vector<TruthSample> truth = turntable_truth();
  const auto est = with_world_error(truth, world_rotation(Vec3::UnitZ(), 2.0 * kDegToRad));
  const RunMetrics m = compute_run_metrics(truth, est);
  EXPECT_NEAR(m.heading_error_rmse_deg, 2.0, 1e-9);
  EXPECT_NEAR(m.heading_error_motion_rmse_deg, 2.0, 1e-9);
  EXPECT_NEAR(m.heading_error_late_rmse_deg, 2.0, 1e-9);
  EXPECT_LT(m.inclination_error_rmse_deg, 1e-9);
  EXPECT_NEAR(m.total_error_rmse_deg, 2.0, 1e-9);
  EXPECT_NEAR(m.total_error_max_deg, 2.0, 1e-9);
  EXPECT_NEAR(m.yaw_error_rmse_deg, 2.0, 1e-9);
  EXPECT_LT(m.pitch_error_rmse_deg, 1e-9);
  ASSERT_TRUE(m.gyro_bias_rmse_rad_s.has_value());
  EXPECT_EQ(*m.gyro_bias_rmse_rad_s, Vec3::Zero());
}

TEST(Metrics, PureRollOffsetIsPureInclination) {
  const std::vector<TruthSample> truth = turntable_truth();
  const auto est = with_world_error(truth, world_rotation(Vec3::UnitX(), 3.0 * kDegToRad));
  const RunMetrics m = compute_run_metrics(truth, est);
  EXPECT_NEAR(m.inclination_error_rmse_deg, 3.0, 1e-9);
  EXPECT_NEAR(m.inclination_error_motion_rmse_deg, 3.0, 1e-9);
  EXPECT_LT(m.heading_error_rmse_deg, 1e-9);
  EXPECT_NEAR(m.total_error_rmse_deg, 3.0, 1e-9);
}

TEST(Metrics, HeadingAndInclinationSplitSwingAndTwist) {
  for (const double heading : {0.5, 10.0, 120.0}) {
    for (const double tilt : {0.0, 1.0, 45.0}) {
      // e = twist(z) ⊗ swing(x): the split recovers both angles exactly.
      const Quat e = world_rotation(Vec3::UnitZ(), heading * kDegToRad) *
                     world_rotation(Vec3::UnitX(), tilt * kDegToRad);
      const Quat q_true = from_euler_zyx(0.7, -0.2, 3.0);
      const AttitudeErrorAngles a = attitude_error_angles(q_true, e * q_true);
      EXPECT_NEAR(a.heading_rad * kRadToDeg, heading, 1e-10);
      EXPECT_NEAR(a.inclination_rad * kRadToDeg, tilt, 1e-10);
      // And the estimate's sign does not matter.
      const Quat flipped = Quat(-(e * q_true).coeffs());
      const AttitudeErrorAngles b = attitude_error_angles(q_true, flipped);
      EXPECT_NEAR(b.heading_rad, a.heading_rad, 1e-14);
      EXPECT_NEAR(b.inclination_rad, a.inclination_rad, 1e-14);
      EXPECT_NEAR(b.total_rad, a.total_rad, 1e-14);
    }
  }
  // Exact near zero (atan2 form): a 1e-9 rad tilt is not lost in acos rounding.
  const AttitudeErrorAngles tiny =
      attitude_error_angles(Quat::Identity(), world_rotation(Vec3::UnitY(), 1e-9));
  EXPECT_NEAR(tiny.inclination_rad, 1e-9, 1e-22);
}

TEST(Metrics, QuaternionComponentRmseIgnoresTheSignOfTheEstimate) {
  std::vector<TruthSample> truth(50);
  std::vector<EstimateSample> est(50);
  const Quat offset = world_rotation(Vec3::UnitZ(), 2.0 * kDegToRad);  // [cos 1°, 0, 0, sin 1°]
  for (std::size_t k = 0; k < truth.size(); ++k) {
    truth[k].t_ns = static_cast<std::int64_t>(k) * 10 * kMs;
    est[k].t_ns = truth[k].t_ns;
    est[k].q_wb = offset;
    // Every other estimate with the opposite sign: the same rotation.
    if (k % 2 == 1) est[k].q_wb = Quat(-offset.coeffs());
  }
  const RunMetrics m = compute_run_metrics(truth, est);
  EXPECT_NEAR(m.quat_component_rmse_wxyz[0], 1.0 - std::cos(kDegToRad), 1e-15);
  EXPECT_EQ(m.quat_component_rmse_wxyz[1], 0.0);
  EXPECT_EQ(m.quat_component_rmse_wxyz[2], 0.0);
  EXPECT_NEAR(m.quat_component_rmse_wxyz[3], std::sin(kDegToRad), 1e-15);
  EXPECT_NEAR(m.total_error_rmse_deg, 2.0, 1e-9);
  EXPECT_FALSE(m.gyro_bias_rmse_rad_s.has_value());  // no bias truth
}

TEST(Metrics, GyroBiasRmsePerAxis) {
  std::vector<TruthSample> truth = turntable_truth(0, 100.0);
  std::vector<EstimateSample> est = with_world_error(truth, Quat::Identity());
  for (std::size_t k = 0; k < est.size(); ++k) {
    const double sign = k % 2 == 0 ? 1.0 : -1.0;
    est[k].gyro_bias += Vec3(0.001, sign * 0.002, k < est.size() / 2 ? 0.0 : 0.004);
  }
  const RunMetrics m = compute_run_metrics(truth, est);
  ASSERT_TRUE(m.gyro_bias_rmse_rad_s.has_value());
  EXPECT_NEAR(m.gyro_bias_rmse_rad_s->x(), 0.001, 1e-15);
  EXPECT_NEAR(m.gyro_bias_rmse_rad_s->y(), 0.002, 1e-15);
  // Half the samples with 0.004: RMSE 0.004·√(n_half/n).
  const double n = static_cast<double>(est.size());
  const double n_err = n - static_cast<double>(est.size() / 2);
  EXPECT_NEAR(m.gyro_bias_rmse_rad_s->z(), 0.004 * std::sqrt(n_err / n), 1e-15);

  truth[3].gyro_bias_rad_s.reset();
  EXPECT_FALSE(compute_run_metrics(truth, est).gyro_bias_rmse_rad_s.has_value());
}

TEST(Metrics, WholeMotionAndLateWindows) {
  // Truth clock starting at 1000 s: the late window counts from the first sample.
  std::vector<TruthSample> truth = turntable_truth(1'000'000 * kMs, 300.0);
  std::vector<EstimateSample> est = with_world_error(truth, Quat::Identity());
  std::size_t motion = 0, late = 0, late_motion = 0;
  for (std::size_t k = 0; k < truth.size(); ++k) {
    const bool moving = truth[k].table_rate_rad_s > 0.0;
    const double t = ns_to_s(truth[k].t_ns) - 1000.0;
    const double error_deg = moving ? 5.0 : (t <= 60.0 ? 20.0 : 1.0);
    est[k].q_wb = world_rotation(Vec3::UnitY(), error_deg * kDegToRad) * truth[k].q_wb;
    motion += moving;
    late += t > 60.0;
    late_motion += moving && t > 60.0;
  }
  MetricsOptions options;
  options.late_window_start_s = 60.0;
  const RunMetrics m = compute_run_metrics(truth, est, options);
  EXPECT_EQ(m.samples, truth.size());
  EXPECT_EQ(m.motion_samples, motion);
  EXPECT_EQ(m.motion_samples, 1000u);
  EXPECT_EQ(m.late_samples, late);
  EXPECT_EQ(m.late_samples, 2400u);  // t = 60.1 … 300.0
  EXPECT_NEAR(m.total_error_motion_rmse_deg, 5.0, 1e-9);
  EXPECT_NEAR(m.inclination_error_motion_rmse_deg, 5.0, 1e-9);
  const double late_expected = std::sqrt(
      (25.0 * static_cast<double>(late_motion) + 1.0 * static_cast<double>(late - late_motion)) /
      static_cast<double>(late));
  EXPECT_NEAR(m.total_error_late_rmse_deg, late_expected, 1e-9);
  const double n = static_cast<double>(truth.size());
  const double early = n - static_cast<double>(late);
  const double whole_expected = std::sqrt((400.0 * early + 25.0 * static_cast<double>(late_motion) +
                                           1.0 * static_cast<double>(late - late_motion)) /
                                          n);
  EXPECT_NEAR(m.total_error_rmse_deg, whole_expected, 1e-9);
  EXPECT_NEAR(m.total_error_final_deg, 1.0, 1e-9);
  EXPECT_NEAR(m.motion_end_time_s, 1200.0, 1e-9);

  // The in-motion flag alone (no rate) selects the same window.
  for (TruthSample& s : truth) {
    s.in_motion = s.table_rate_rad_s > 0.0;
    s.table_rate_rad_s = 0.0;
  }
  EXPECT_EQ(compute_run_metrics(truth, est).motion_samples, 1000u);
  // A window without samples gives NaN.
  for (TruthSample& s : truth) s.in_motion = false;
  EXPECT_TRUE(std::isnan(compute_run_metrics(truth, est).total_error_motion_rmse_deg));
}

TEST(Metrics, YawAndPitchErrorsAreWrapped) {
  std::vector<TruthSample> truth(1);
  std::vector<EstimateSample> est(1);
  truth[0].q_wb = from_euler_zyx(179.0 * kDegToRad, 10.0 * kDegToRad, 0.0);
  est[0].q_wb = from_euler_zyx(-179.0 * kDegToRad, 13.0 * kDegToRad, 0.0);
  const std::vector<ErrorSample> series = attitude_error_series(truth, est);
  ASSERT_EQ(series.size(), 1u);
  EXPECT_NEAR(series[0].yaw_error_deg, 2.0, 1e-9);
  EXPECT_NEAR(series[0].pitch_error_deg, 3.0, 1e-9);
  EXPECT_NEAR(wrap_angle(3.5 * kPi), -0.5 * kPi, 1e-15);
}

// Error after the motion (which ends at 200 s): 10°·exp(−(t − 200)/5) crosses 1° at
// 5·ln 10 = 11.513 s.
std::vector<EstimateSample> decaying_error(const std::vector<TruthSample>& truth) {
  std::vector<EstimateSample> est = with_world_error(truth, Quat::Identity());
  for (std::size_t k = 0; k < truth.size(); ++k) {
    const double t = ns_to_s(truth[k].t_ns);
    const double error_deg = t <= 200.0 ? 10.0 : 10.0 * std::exp(-(t - 200.0) / 5.0);
    est[k].q_wb = world_rotation(Vec3::UnitZ(), error_deg * kDegToRad) * truth[k].q_wb;
  }
  return est;
}

TEST(Metrics, SettlingTimeOfADecayingError) {
  const std::vector<TruthSample> truth = turntable_truth();
  std::vector<EstimateSample> est = decaying_error(truth);
  RunMetrics m = compute_run_metrics(truth, est);
  EXPECT_EQ(m.settling_status, SettlingStatus::kSettled);
  ASSERT_TRUE(m.settling_time_s.has_value());
  EXPECT_NEAR(*m.settling_time_s, 11.6, 1e-9);  // first 10 Hz sample below 1° (11.513 → 11.6)
  EXPECT_NEAR(m.motion_end_time_s, 200.0, 1e-9);

  // A threshold of 0.1° settles at 5·ln 100 = 23.03 s → 23.1 s.
  MetricsOptions options;
  options.settling_threshold_deg = 0.1;
  m = compute_run_metrics(truth, est, options);
  ASSERT_TRUE(m.settling_time_s.has_value());
  EXPECT_NEAR(*m.settling_time_s, 23.1, 1e-9);

  // A late excursion above 1° moves the settling point after it.
  const std::size_t k250 = 2500;
  est[k250].q_wb = world_rotation(Vec3::UnitX(), 1.5 * kDegToRad) * truth[k250].q_wb;
  m = compute_run_metrics(truth, est);
  ASSERT_TRUE(m.settling_time_s.has_value());
  EXPECT_NEAR(*m.settling_time_s, 50.1, 1e-9);
}

TEST(Metrics, SettlingNeverAndWithoutMotion) {
  const std::vector<TruthSample> truth = turntable_truth();
  // A constant 2° error never settles below 1°: reported as "never", not as a number.
  RunMetrics m = compute_run_metrics(
      truth, with_world_error(truth, world_rotation(Vec3::UnitZ(), 2.0 * kDegToRad)));
  EXPECT_EQ(m.settling_status, SettlingStatus::kNeverSettled);
  EXPECT_FALSE(m.settling_time_s.has_value());

  // Already below the threshold at every sample after the motion: 0.
  m = compute_run_metrics(truth,
                          with_world_error(truth, world_rotation(Vec3::UnitZ(), 0.5 * kDegToRad)));
  EXPECT_EQ(m.settling_status, SettlingStatus::kSettled);
  EXPECT_EQ(m.settling_time_s, 0.0);

  // No motion at all: nothing to measure from.
  std::vector<TruthSample> still = truth;
  for (TruthSample& s : still) s.table_rate_rad_s = 0.0;
  m = compute_run_metrics(still, with_world_error(still, Quat::Identity()));
  EXPECT_EQ(m.settling_status, SettlingStatus::kNoMotion);
  EXPECT_FALSE(m.settling_time_s.has_value());
  EXPECT_TRUE(std::isnan(m.motion_end_time_s));
}

TEST(Metrics, ContainerAccelerationAtRestWithATiltError) {
  // At rest a_W = 0 and f_B = −Rᵀg. A world roll error θ gives a_est − a_true =
  // (Rx(θ) − I)(−g) = [0, g sin θ, g(1 − cos θ)].
  const Quat q_true = from_euler_zyx(0.3, 0.0, kPi);
  const double theta = 2.0 * kDegToRad;
  std::vector<TriadSample> acc;
  std::vector<Vec3> a_true;
  std::vector<EstimateSample> est;
  for (int k = 0; k < 100; ++k) {
    const std::int64_t t = k * 10 * kMs;
    acc.push_back({t + 3 * kMs, q_true.conjugate() * (-gravity_world())});
    a_true.push_back(Vec3::Zero());
    EstimateSample e;
    e.t_ns = t;
    e.q_wb = world_rotation(Vec3::UnitX(), theta) * q_true;
    est.push_back(e);
  }
  const ContainerAccelerationError err = container_acceleration_error(acc, a_true, est);
  EXPECT_EQ(err.samples, 100u);
  EXPECT_NEAR(err.rmse_mps2.x(), 0.0, 1e-13);
  EXPECT_NEAR(err.rmse_mps2.y(), kGravity * std::sin(theta), 1e-13);
  EXPECT_NEAR(err.rmse_mps2.z(), kGravity * (1.0 - std::cos(theta)), 1e-13);
  EXPECT_NEAR(err.norm_rmse_mps2, 2.0 * kGravity * std::sin(theta / 2.0), 1e-13);

  EXPECT_THROW(container_acceleration_error(acc, std::vector<Vec3>(3), est), std::invalid_argument);
}

TEST(Metrics, ContainerAccelerationOnTheTurntableUsesSameOrPreviousEstimate) {
  // Sensor at r = 0.1 m on a table turning at 90 °/s: a_W = −ω² p (centripetal).
  const double w = 90.0 * kDegToRad;
  const double r = 0.1;
  const Quat chip_up = from_euler_zyx(0.0, 0.0, kPi);
  auto truth_at = [&](std::int64_t t_ns, Quat& q, Vec3& a_w) {
    const double angle = w * ns_to_s(t_ns);
    q = from_euler_zyx(angle, 0.0, 0.0) * chip_up;
    a_w = -w * w * r * Vec3(std::cos(angle), std::sin(angle), 0.0);
  };
  std::vector<EstimateSample> est;
  for (int k = 0; k < 300; ++k) {
    EstimateSample e;
    e.t_ns = k * 10 * kMs;
    Vec3 unused;
    truth_at(e.t_ns, e.q_wb, unused);
    est.push_back(e);
  }
  std::vector<TriadSample> acc;
  std::vector<Vec3> a_true;
  for (int k = -2; k < 300; ++k) {  // the first two precede every estimate: skipped
    const std::int64_t t = k * 10 * kMs;
    Quat q;
    Vec3 a_w;
    truth_at(t, q, a_w);
    acc.push_back({t, q.conjugate() * (a_w - gravity_world())});
    a_true.push_back(a_w);
  }
  ContainerAccelerationError err = container_acceleration_error(acc, a_true, est);
  EXPECT_EQ(err.samples, 300u);
  EXPECT_LT(err.norm_rmse_mps2, 1e-13);  // same timestamps: the exact estimate

  // Accelerometer 4 ms after each estimate: the previous estimate lags by ω·4 ms, so the
  // rotated gravity stays vertical and only the centripetal vector is off by that angle.
  for (std::size_t i = 0; i < acc.size(); ++i) {
    acc[i].t_ns += 4 * kMs;
    Quat q;
    truth_at(acc[i].t_ns, q, a_true[i]);
    acc[i].v = q.conjugate() * (a_true[i] - gravity_world());
  }
  err = container_acceleration_error(acc, a_true, est);
  EXPECT_EQ(err.samples, 300u);
  const double lag = w * 0.004;
  EXPECT_NEAR(err.norm_rmse_mps2, w * w * r * 2.0 * std::sin(lag / 2.0), 1e-12);
}

TEST(Metrics, ComputeAllIncludesContainerAccelerationAndChecksAlignment) {
  const std::vector<TruthSample> truth = turntable_truth(0, 10.0);
  const std::vector<EstimateSample> est = with_world_error(truth, Quat::Identity());
  std::vector<TriadSample> acc;
  std::vector<Vec3> a_true;
  for (const TruthSample& s : truth) {
    acc.push_back({s.t_ns, s.q_wb.conjugate() * (-gravity_world())});
    a_true.push_back(Vec3::Zero());
  }
  const RunMetrics m = compute_run_metrics(truth, est, acc, a_true);
  ASSERT_TRUE(m.container_acceleration.has_value());
  EXPECT_EQ(m.container_acceleration->samples, truth.size());
  EXPECT_LT(m.container_acceleration->norm_rmse_mps2, 1e-13);
  EXPECT_FALSE(compute_run_metrics(truth, est).container_acceleration.has_value());

  std::vector<EstimateSample> shifted = est;
  shifted[5].t_ns += 1;
  EXPECT_THROW(compute_run_metrics(truth, shifted), std::invalid_argument);
  shifted.pop_back();
  EXPECT_THROW(compute_run_metrics(truth, shifted), std::invalid_argument);
  EXPECT_THROW(compute_run_metrics({}, {}), std::invalid_argument);
  MetricsOptions bad;
  bad.settling_threshold_deg = 0.0;
  EXPECT_THROW(compute_run_metrics(truth, est, bad), std::invalid_argument);
  bad = {};
  bad.late_window_start_s = std::nan("");
  EXPECT_THROW(compute_run_metrics(truth, est, bad), std::invalid_argument);
}

TEST(Metrics, MarkMotionFromIntervals) {
  std::vector<TruthSample> truth = turntable_truth(0, 10.0);
  for (TruthSample& s : truth) s.table_rate_rad_s = 0.0;
  const MotionInterval intervals[] = {{2'000 * kMs, 3'000 * kMs}, {5'000 * kMs, 5'050 * kMs}};
  mark_motion(truth, intervals);
  std::size_t moving = 0;
  for (const TruthSample& s : truth) moving += s.in_motion;
  EXPECT_EQ(moving, 11u + 1u);  // 2.0 … 3.0 s inclusive, and 5.0 s
}

}  // namespace
}  // namespace imurig::est
