// Gyro and accelerometer bias from rest phases, and the stillness detector that finds them, on
// simulated turntable runs (rest, rotation, rest) with drawn turn-on biases.
#include "estimators/bias_calibration.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <limits>
#include <stdexcept>
#include <vector>

#include "estimators/stillness.hpp"
#include "rig/sim/sim_profiles.hpp"
#include "rig/sim/simulated_run.hpp"

namespace imurig::est {
namespace {

// A `realistic` sensor (turn-on gyro bias σ 1/3 °/s, accelerometer bias σ 0.26 m/s², scale and
// misalignment) on a level table (no axis tilt, so the accelerometer sees exactly g on z), the
// paper's scenario 1: 100 s rest, 13 turns at 18 °/s, rest to 600 s.
struct Run {
  sim::SimConfig config;
  sim::ScriptedProfile profile;
  sim::SimulatedRun run;
};

sim::SimConfig level_realistic() {
  sim::SimConfig c = sim::make_sim_config(sim::SimProfile::kRealistic);
  c.world.q_world_table = Quat::Identity();
  return c;
}

const sim::SimulatedRun& scenario_run() {
  static const sim::SimConfig config = level_realistic();
  static const sim::ScriptedProfile profile =
      sim::scenario_profile(sim::paper_scenarios()[0], config);
  static const sim::SimulatedRun run = sim::simulate_run(config, profile, 5);
  return run;
}

// Mean of the true gyro and accelerometer bias over the gyro samples in [start, end).
Vec3 mean_true_gyro_bias(const sim::SimulatedRun& run, std::int64_t start, std::int64_t end) {
  Vec3 sum = Vec3::Zero();
  int n = 0;
  for (const sim::TruthSample& t : run.truth) {
    if (t.t_ns >= start && t.t_ns < end) {
      sum += t.gyro_bias_b;
      ++n;
    }
  }
  return sum / n;
}

TEST(Stillness, FindsTheRestPhasesOfASimulatedRun) {
  const sim::SimulatedRun& run = scenario_run();
  const StillnessResult still = detect_stillness(run.recording);
  ASSERT_EQ(still.intervals.size(), 2u);
  const std::int64_t t0 = run.recording.gyr.front().t_ns;
  const std::int64_t t_end = run.recording.gyr.back().t_ns;
  // Before: from the first sample to within one window (1 s) of the motion start.
  EXPECT_EQ(still.intervals[0].start_ns, t0);
  EXPECT_LE(still.intervals[0].end_ns, run.motion_start_ns);
  EXPECT_GT(still.intervals[0].end_ns, run.motion_start_ns - s_to_ns(1.01));
  // After: from within one window of the motion end to the last sample.
  EXPECT_GE(still.intervals[1].start_ns, run.motion_end_ns);
  EXPECT_LT(still.intervals[1].start_ns, run.motion_end_ns + s_to_ns(1.01));
  EXPECT_EQ(still.intervals[1].end_ns, t_end);
  // Every window is classified against the truth: still windows lie outside the motion.
  for (const StillnessWindow& w : still.windows) {
    const bool overlaps_motion = w.end_ns >= run.motion_start_ns && w.start_ns <= run.motion_end_ns;
    if (w.still) {
      EXPECT_FALSE(overlaps_motion) << ns_to_s(w.start_ns);
    }
    if (!overlaps_motion) {
      EXPECT_TRUE(w.still) << ns_to_s(w.start_ns);
    }
  }
  EXPECT_NEAR(still.intervals[0].duration_s(), 100.0, 1.01);
}

TEST(Stillness, GapsHandlingAndBadSamplesAreNotRest) {
  ImuRecording rec = scenario_run().recording;
  // A burst of handling: large gyro noise at 20–23 s; a NaN at 40 s.
  for (TriadSample& s : rec.gyr) {
    const double t = ns_to_s(s.t_ns);
    if (t >= 20.0 && t < 23.0) s.v += Vec3(0.2, -0.2, 0.2) * ((s.t_ns / 10'000'000) % 2 ? 1 : -1);
    if (t >= 40.0 && t < 40.01) s.v.x() = std::numeric_limits<double>::quiet_NaN();
  }
  const StillnessResult still = detect_stillness(rec);
  ASSERT_GE(still.intervals.size(), 3u);
  EXPECT_LE(still.intervals[0].end_ns, s_to_ns(20.0));
  EXPECT_GE(still.intervals[1].start_ns, s_to_ns(23.0));
  EXPECT_LE(still.intervals[1].end_ns, s_to_ns(40.0));
  EXPECT_TRUE(detect_stillness(ImuRecording{}).intervals.empty());
  StillnessParams bad;
  bad.window_s = 0.0;
  EXPECT_THROW(detect_stillness(rec, bad), std::invalid_argument);
}

TEST(BiasCalibration, FirstSixtySecondsMatchTheSimulatedBiasWithinItsNoise) {
  const sim::SimulatedRun& run = scenario_run();
  const BiasCalibration cal = calibrate_bias(run.recording);
  ASSERT_TRUE(cal.ok()) << cal.message;
  EXPECT_EQ(cal.mode, BiasWindowMode::kFirst);
  EXPECT_EQ(cal.gyr_samples, 6000u);
  const std::int64_t t0 = run.recording.gyr.front().t_ns;
  const Vec3 truth = mean_true_gyro_bias(run, t0, t0 + s_to_ns(60.0));
  ASSERT_GT(truth.norm(), 0.1 * kDegToRad);  // a drawn turn-on bias, not zero
  for (int k = 0; k < 3; ++k) {
    EXPECT_NEAR(cal.gyro_bias_rad_s(k), truth(k), 4.0 * cal.gyro_bias_sigma_rad_s(k)) << k;
  }
  // σ of the mean: the per-sample noise N/√Δt (with LSB²/12) over √6000.
  const Vec3 per_sample = (Vec3(0.025, 0.046, 0.007) * kDegToRad / 0.1)
                              .cwiseProduct(Vec3(0.025, 0.046, 0.007) * kDegToRad / 0.1);
  for (int k = 0; k < 3; ++k) {
    const double lsb = kDegToRad / 16.0;
    const double expected = std::sqrt(per_sample(k) + lsb * lsb / 12.0);
    EXPECT_NEAR(cal.gyro_std_rad_s(k), expected, 0.05 * expected) << k;
  }
  // Accelerometer: what one orientation determines, b + (I + S + M − I)·[0, 0, g].
  ASSERT_TRUE(cal.has_acc);
  ASSERT_TRUE(cal.acc_bias_determined);
  const Vec3 f_rest(0.0, 0.0, kGravity);
  const Vec3 acc_truth =
      run.truth.front().acc_bias_b + (run.acc_error_matrix - Mat3::Identity()) * f_rest;
  for (int k = 0; k < 3; ++k) {
    EXPECT_NEAR(cal.acc_bias_mps2(k), acc_truth(k), 4.0 * cal.acc_bias_sigma_mps2(k) + 1e-4) << k;
  }
  EXPECT_NEAR(cal.acc_norm_error_mps2, (f_rest + acc_truth).norm() - kGravity, 0.003);
  EXPECT_LT(cal.mounting_angle_rad, 3.0 * kDegToRad);
  ASSERT_EQ(cal.intervals.size(), 1u);
  EXPECT_NEAR(cal.rest_s, 59.99, 1e-9);
  ::testing::Test::RecordProperty("gyro_bias_error_dps",
                                  std::to_string((cal.gyro_bias_rad_s - truth).norm() * kRadToDeg));
}

TEST(BiasCalibration, AutoUsesEveryRestPhase) {
  const sim::SimulatedRun& run = scenario_run();
  BiasCalibrationOptions options;
  options.mode = BiasWindowMode::kAuto;
  const BiasCalibration cal = calibrate_bias(run.recording, options);
  ASSERT_TRUE(cal.ok()) << cal.message;
  ASSERT_EQ(cal.intervals.size(), 2u);
  Vec3 sum = Vec3::Zero();
  std::size_t n = 0;
  for (const BiasInterval& iv : cal.intervals) {
    EXPECT_TRUE(iv.end_ns < run.motion_start_ns || iv.start_ns > run.motion_end_ns);
    sum +=
        mean_true_gyro_bias(run, iv.start_ns, iv.end_ns + 1) * static_cast<double>(iv.gyr_samples);
    n += iv.gyr_samples;
  }
  EXPECT_EQ(n, cal.gyr_samples);
  const Vec3 truth = sum / static_cast<double>(n);
  for (int k = 0; k < 3; ++k) {
    EXPECT_NEAR(cal.gyro_bias_rad_s(k), truth(k), 4.0 * cal.gyro_bias_sigma_rad_s(k)) << k;
  }
  EXPECT_GT(cal.rest_s, 300.0);
  EXPECT_GT(cal.gyro_interval_spread_rad_s, 0.0);  // the bias random walk moves it
}

TEST(BiasCalibration, BadInputIsRefusedWithItsReason) {
  const ImuRecording& rec = scenario_run().recording;
  // Empty.
  const BiasCalibration empty = calibrate_bias(ImuRecording{});
  EXPECT_EQ(empty.status, BiasStatus::kNoGyro);
  EXPECT_FALSE(empty.message.empty());
  // Too short for the paper's window.
  ImuRecording short_rec;
  for (const TriadSample& s : rec.gyr) {
    if (ns_to_s(s.t_ns) < 30.0) short_rec.gyr.push_back(s);
  }
  const BiasCalibration too_short = calibrate_bias(short_rec);
  EXPECT_EQ(too_short.status, BiasStatus::kTooShort);
  EXPECT_NE(too_short.message.find("30 s long"), std::string::npos) << too_short.message;
  // Too few samples in a short window.
  BiasCalibrationOptions tiny;
  tiny.first_window_s = 0.5;
  EXPECT_EQ(calibrate_bias(rec, tiny).status, BiasStatus::kTooFewSamples);
  // NaN in the window.
  ImuRecording with_nan = rec;
  with_nan.gyr[123].v.y() = std::numeric_limits<double>::quiet_NaN();
  BiasCalibrationOptions unchecked;
  unchecked.check_first_window = false;
  EXPECT_EQ(calibrate_bias(with_nan, unchecked).status, BiasStatus::kNonFinite);
  EXPECT_EQ(calibrate_bias(with_nan).status, BiasStatus::kNotAtRest);  // its window is not still
  // A stuck (constant) channel.
  ImuRecording stuck = rec;
  for (TriadSample& s : stuck.acc) s.v.x() = 0.0;
  const BiasCalibration stuck_cal = calibrate_bias(stuck);
  EXPECT_EQ(stuck_cal.status, BiasStatus::kConstantChannel);
  EXPECT_NE(stuck_cal.message.find("accelerometer x is constant"), std::string::npos)
      << stuck_cal.message;
  // Gyro only: the gyro bias alone.
  ImuRecording gyro_only = rec;
  gyro_only.acc.clear();
  const BiasCalibration g = calibrate_bias(gyro_only);
  ASSERT_TRUE(g.ok()) << g.message;
  EXPECT_FALSE(g.has_acc);
  // Invalid options are setup errors.
  BiasCalibrationOptions bad;
  bad.first_window_s = -1.0;
  EXPECT_THROW(calibrate_bias(rec, bad), std::invalid_argument);
  EXPECT_EQ(to_string(BiasStatus::kNotAtRest), "not_at_rest");
}

TEST(BiasCalibration, MotionInTheFirstWindowIsRefusedAndAutoFindsTheRest) {
  // 20 s rest, then the table turns: the paper's 60 s window would average the rotation in.
  static const sim::SimConfig config = [] {
    sim::SimConfig c = level_realistic();
    c.record_s = 90.0;
    return c;
  }();
  static const sim::ScriptedProfile profile(
      {sim::ProfilePhase::rest(20.0), sim::ProfilePhase::revolutions_at(kPi / 2, 10.0),
       sim::ProfilePhase::rest(25.0)},
      config.table_accel_rad_s2);
  const sim::SimulatedRun run = sim::simulate_run(config, profile, 6);
  const BiasCalibration first = calibrate_bias(run.recording);
  EXPECT_EQ(first.status, BiasStatus::kNotAtRest);
  EXPECT_NE(first.message.find("not at rest: at t = 20 s"), std::string::npos) << first.message;
  BiasCalibrationOptions options;
  options.mode = BiasWindowMode::kAuto;
  const BiasCalibration autocal = calibrate_bias(run.recording, options);
  ASSERT_TRUE(autocal.ok()) << autocal.message;
  EXPECT_EQ(autocal.intervals.size(), 2u);
  // A recording that is never at rest.
  ImuRecording moving;
  for (const TriadSample& s : run.recording.gyr) {
    if (s.t_ns > run.motion_start_ns + s_to_ns(1.0) && s.t_ns < run.motion_end_ns - s_to_ns(1.0)) {
      moving.gyr.push_back(s);
    }
  }
  const BiasCalibration none = calibrate_bias(moving, options);
  EXPECT_EQ(none.status, BiasStatus::kNoRest);
  EXPECT_NE(none.message.find("found 0 s of rest"), std::string::npos) << none.message;
}

TEST(BiasCalibration, MountingAssumptionIsChecked) {
  // Chip down: the accelerometer reads −g on z at rest.
  static const sim::SimConfig config = [] {
    sim::SimConfig c = level_realistic();
    c.world.q_table_sensor = Quat::Identity();
    c.record_s = 61.0;
    return c;
  }();
  static const sim::ScriptedProfile profile({sim::ProfilePhase::rest(61.0)});
  const sim::SimulatedRun run = sim::simulate_run(config, profile, 7);
  const BiasCalibration up = calibrate_bias(run.recording);
  EXPECT_EQ(up.status, BiasStatus::kMountingMismatch);
  EXPECT_NE(up.message.find("assumed mounting"), std::string::npos) << up.message;
  BiasCalibrationOptions down;
  down.expected_rest_specific_force = Vec3(0.0, 0.0, -kGravity);
  const BiasCalibration ok = calibrate_bias(run.recording, down);
  ASSERT_TRUE(ok.ok()) << ok.message;
  const Vec3 f_rest(0.0, 0.0, -kGravity);
  const Vec3 truth =
      run.truth.front().acc_bias_b + (run.acc_error_matrix - Mat3::Identity()) * f_rest;
  EXPECT_LT((ok.acc_bias_mps2 - truth).cwiseAbs().maxCoeff(), 0.01);
  // No mounting assumed: only the gravity-aligned part.
  BiasCalibrationOptions none;
  none.expected_rest_specific_force = Vec3::Zero();
  const BiasCalibration norm_only = calibrate_bias(run.recording, none);
  ASSERT_TRUE(norm_only.ok());
  EXPECT_FALSE(norm_only.acc_bias_determined);
  EXPECT_NEAR(norm_only.acc_norm_error_mps2, (f_rest + truth).norm() - kGravity, 0.003);
}

}  // namespace
}  // namespace imurig::est
