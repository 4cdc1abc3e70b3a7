#include "estimators/replay.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <cstdint>
#include <string>
#include <vector>

#include "estimators/quaternion.hpp"
#include "rig/sim/normal.hpp"

namespace imurig::est {
namespace {

// A real, minimal estimator for driving the replay: integrates the gyro (q ⊗ Exp(ω dt)) and logs
// every call with the state time it was made at, so the tests see exactly what the driver did.
// The state clock starts at the first propagation's origin, given by the test (t0_ns).
class GyroIntegrator final : public AttitudeEstimator {
 public:
  struct Call {
    char kind;              // 'g', 'a', 'm'
    std::int64_t t_ns;      // state time when the call was made (after the step for 'g')
    double dt_s;            // 'g' only
    Vec3 value;             // rate for 'g', measurement otherwise
    std::size_t gyr_calls;  // update_gyr calls before this call
  };

  explicit GyroIntegrator(std::int64_t t0_ns) : t0_ns_(t0_ns) {}

  std::string_view name() const noexcept override { return "test-gyro-integrator"; }
  void update_gyr(const Vec3& gyr, double dt_s) noexcept override {
    diag_.last_flags = 0;
    q_ = integrate_body_rate(q_, gyr - bias_, dt_s);
    elapsed_s_ += dt_s;
    ++gyr_calls_;
    calls_.push_back({'g', state_t_ns(), dt_s, gyr, gyr_calls_ - 1});
    if (flag_large_steps_ && dt_s > 0.05) diag_.raise(kFlagBadTimeStep);
  }
  void update_acc(const Vec3& acc) noexcept override {
    diag_.last_flags = 0;
    calls_.push_back({'a', state_t_ns(), 0.0, acc, gyr_calls_});
    ++acc_calls_;
  }
  void update_mag(const Vec3& mag) noexcept override {
    diag_.last_flags = 0;
    calls_.push_back({'m', state_t_ns(), 0.0, mag, gyr_calls_});
    ++mag_calls_;
    if (flag_mag_) diag_.raise(kFlagMagRejected);
  }
  Quat attitude() const noexcept override { return q_; }
  // Reports the measurement counts through the bias so the tests can see, in the replay output,
  // which events had been applied when the sample was taken.
  Vec3 gyro_bias() const noexcept override {
    return Vec3(static_cast<double>(acc_calls_), static_cast<double>(mag_calls_),
                static_cast<double>(gyr_calls_));
  }
  void reset(const Quat& q_wb, const Vec3& bias) noexcept override {
    q_ = q_wb;
    bias_ = bias;
    diag_ = {};
  }
  const Diagnostics& diagnostics() const noexcept override { return diag_; }

  std::int64_t state_t_ns() const { return t0_ns_ + s_to_ns(elapsed_s_); }
  const std::vector<Call>& calls() const { return calls_; }

  bool flag_large_steps_ = false;
  bool flag_mag_ = false;

 private:
  std::int64_t t0_ns_;
  double elapsed_s_ = 0.0;
  Quat q_ = Quat::Identity();
  Vec3 bias_ = Vec3::Zero();
  Diagnostics diag_;
  std::size_t gyr_calls_ = 0;
  std::size_t acc_calls_ = 0;
  std::size_t mag_calls_ = 0;
  std::vector<Call> calls_;
};

constexpr std::int64_t kMs = 1'000'000;

TEST(Replay, ConstantRateOverJitteredTimestampsIntegratesExactly) {
  sim::NormalGenerator rng(11);
  const Vec3 omega(0.3, -0.2, 0.5);  // rad/s, constant: every product of Exp(ω dt) commutes
  ImuRecording rec;
  std::int64_t t = 1'000 * kMs;
  for (int k = 0; k < 2000; ++k) {
    rec.gyr.push_back({t, omega});
    rec.acc.push_back(
        {t + static_cast<std::int64_t>(rng.uniform() * 9.0 * kMs), Vec3(0, 0, -9.81)});
    t += 10 * kMs + static_cast<std::int64_t>((rng.uniform() - 0.5) * 4.0 * kMs);  // ±2 ms jitter
  }
  for (std::int64_t tm = 1'003 * kMs; tm < rec.gyr.back().t_ns; tm += 25 * kMs) {
    rec.mag.push_back({tm, Vec3(20, 0, 40)});
  }

  GyroIntegrator est(rec.gyr.front().t_ns);
  const std::vector<EstimateSample> out = replay(rec, est);
  ASSERT_EQ(out.size(), rec.gyr.size());
  double worst = 0.0;
  for (std::size_t k = 0; k < out.size(); ++k) {
    ASSERT_EQ(out[k].t_ns, rec.gyr[k].t_ns);
    const double elapsed = ns_to_s(rec.gyr[k].t_ns - rec.gyr.front().t_ns);
    worst = std::max(worst, attitude_angle(out[k].q_wb, quat_exp(omega * elapsed)));
  }
  // 20 s at 0.62 rad/s: 12 rad of rotation accumulated over ~5000 sub-steps.
  EXPECT_LT(worst, 1e-11);
  // Every accelerometer and magnetometer sample was applied at its own time.
  for (const auto& call : est.calls()) {
    if (call.kind == 'g') continue;
    const auto& stream = call.kind == 'a' ? rec.acc : rec.mag;
    bool found = false;
    for (const TriadSample& s : stream) found = found || std::llabs(s.t_ns - call.t_ns) <= 1;
    EXPECT_TRUE(found) << call.kind << " at " << call.t_ns;
  }
}

TEST(Replay, MagnetometerBetweenGyroSamplesIsAppliedAtItsOwnTime) {
  ImuRecording rec;
  rec.gyr = {{0, Vec3(0.1, 0, 0)}, {10 * kMs, Vec3(0.2, 0, 0)}, {20 * kMs, Vec3(0.3, 0, 0)}};
  rec.acc = {{7 * kMs, Vec3(0, 0, -9.81)}};
  rec.mag = {{13 * kMs, Vec3(20, 0, 40)}};
  GyroIntegrator est(0);
  const std::vector<EstimateSample> out = replay(rec, est);
  ASSERT_EQ(out.size(), 3u);

  const auto& calls = est.calls();
  const std::string kinds = [&] {
    std::string s;
    for (const auto& c : calls) s += c.kind;
    return s;
  }();
  EXPECT_EQ(kinds, "gaggmg");
  // gyro(0) held → propagate 7 ms → acc at 7 ms → 3 ms to gyro(10) → 3 ms → mag at 13 ms → 7 ms.
  EXPECT_NEAR(calls[0].dt_s, 0.007, 1e-15);
  EXPECT_EQ(calls[1].t_ns, 7 * kMs);
  EXPECT_NEAR(calls[2].dt_s, 0.003, 1e-15);
  EXPECT_NEAR(calls[3].dt_s, 0.003, 1e-15);
  EXPECT_EQ(calls[4].kind, 'm');
  EXPECT_EQ(calls[4].t_ns, 13 * kMs);
  EXPECT_NEAR(calls[5].dt_s, 0.007, 1e-15);
  // Zero-order hold: each step uses the latest gyro sample at its start.
  EXPECT_EQ(calls[0].value.x(), 0.1);
  EXPECT_EQ(calls[2].value.x(), 0.1);
  EXPECT_EQ(calls[3].value.x(), 0.2);
  EXPECT_EQ(calls[5].value.x(), 0.2);
  // The last gyro sample's rate is held but never integrated (no event after it).
  EXPECT_NEAR(euler_zyx(out[2].q_wb).z(), 0.1 * 0.010 + 0.2 * 0.010, 1e-15);
}

TEST(Replay, EventsAtTheGyroTimeAreAppliedGyroAccMagBeforeTheOutput) {
  ImuRecording rec;
  rec.gyr = {{0, Vec3::Zero()}, {10 * kMs, Vec3::Zero()}};
  rec.acc = {{10 * kMs, Vec3(0, 0, -9.81)}};
  rec.mag = {{0, Vec3(20, 0, 40)}, {10 * kMs, Vec3(20, 0, 40)}};
  GyroIntegrator est(0);
  const std::vector<EstimateSample> out = replay(rec, est);
  ASSERT_EQ(out.size(), 2u);
  std::string kinds;
  for (const auto& c : est.calls()) kinds += c.kind;
  EXPECT_EQ(kinds, "mgam");
  // Output k sees every event at its time (bias reports [acc calls, mag calls, gyro calls]).
  EXPECT_EQ(out[0].gyro_bias, Vec3(0, 1, 0));
  EXPECT_EQ(out[1].gyro_bias, Vec3(1, 2, 1));
}

TEST(Replay, GapsArePropagatedWithTheHeldRateAndMagnetometerKeepsItsTimes) {
  const Vec3 omega(0, 0, 0.4);
  ImuRecording rec;
  for (int k = 0; k < 50; ++k) rec.gyr.push_back({k * 10 * kMs, omega});
  for (int k = 100; k < 150; ++k) rec.gyr.push_back({k * 10 * kMs, omega});  // 0.51 s gap
  for (std::int64_t t = 5 * kMs; t < 1'500 * kMs; t += 25 * kMs)
    rec.mag.push_back({t, Vec3(20, 0, 40)});
  GyroIntegrator est(0);
  est.flag_large_steps_ = true;
  const std::vector<EstimateSample> out = replay(rec, est);
  ASSERT_EQ(out.size(), 100u);
  EXPECT_LT(attitude_angle(out.back().q_wb, quat_exp(omega * 1.49)), 1e-13);
  // The magnetometer samples inside the gap were applied at their own times, sub-stepping the
  // gap, so no single step spans it and no large-step flag was raised.
  std::size_t in_gap = 0;
  for (const auto& c : est.calls()) {
    if (c.kind != 'm') continue;
    EXPECT_EQ(c.t_ns % (25 * kMs), 5 * kMs);
    if (c.t_ns > 490 * kMs && c.t_ns < 1'000 * kMs) ++in_gap;
  }
  EXPECT_EQ(in_gap, 20u);
  for (const EstimateSample& s : out) EXPECT_EQ(s.flags, 0u);

  // Without the magnetometer the gap is one step, which this estimator flags.
  rec.mag.clear();
  GyroIntegrator est2(0);
  est2.flag_large_steps_ = true;
  const std::vector<EstimateSample> out2 = replay(rec, est2);
  ASSERT_EQ(out2.size(), 100u);
  EXPECT_EQ(out2[50].flags, static_cast<std::uint32_t>(kFlagBadTimeStep));
  EXPECT_EQ(out2[49].flags, 0u);
  EXPECT_EQ(out2[51].flags, 0u);
  EXPECT_LT(attitude_angle(out2.back().q_wb, quat_exp(omega * 1.49)), 1e-13);
}

TEST(Replay, RecordingWithoutMagnetometer) {
  ImuRecording rec;
  for (int k = 0; k < 100; ++k) {
    rec.gyr.push_back({k * 10 * kMs, Vec3(0.1, 0, 0)});
    rec.acc.push_back({k * 10 * kMs + 3 * kMs, Vec3(0, 0, -9.81)});
  }
  GyroIntegrator est(0);
  const std::vector<EstimateSample> out = replay(rec, est);
  ASSERT_EQ(out.size(), 100u);
  // The accelerometer sample after the last gyro sample is not applied: 99 of 100.
  EXPECT_EQ(out.back().gyro_bias, Vec3(99, 0, 198));
  EXPECT_LT(attitude_angle(out.back().q_wb, quat_exp(Vec3(0.1 * 0.99, 0, 0))), 1e-14);
}

TEST(Replay, AccelerometerBeforeTheFirstGyroIsAppliedWithoutPropagation) {
  ImuRecording rec;
  rec.acc = {{0, Vec3(0, 0, -9.81)}, {5 * kMs, Vec3(0, 0, -9.81)}, {15 * kMs, Vec3(0, 0, -9.81)}};
  rec.mag = {{2 * kMs, Vec3(20, 0, 40)}};
  rec.gyr = {{10 * kMs, Vec3(1, 0, 0)}, {20 * kMs, Vec3(1, 0, 0)}};
  GyroIntegrator est(10 * kMs);
  const std::vector<EstimateSample> out = replay(rec, est);
  ASSERT_EQ(out.size(), 2u);
  std::string kinds;
  for (const auto& c : est.calls()) kinds += c.kind;
  EXPECT_EQ(kinds, "amagag");
  for (int i = 0; i < 3; ++i) EXPECT_EQ(est.calls()[static_cast<std::size_t>(i)].gyr_calls, 0u);
  EXPECT_EQ(out[0].q_wb.coeffs(), Quat::Identity().coeffs());
  EXPECT_EQ(out[0].gyro_bias, Vec3(2, 1, 0));
  EXPECT_EQ(est.calls()[4].t_ns, 15 * kMs);
  EXPECT_LT(attitude_angle(out[1].q_wb, quat_exp(Vec3(0.010, 0, 0))), 1e-15);
}

TEST(Replay, FlagsAreRecordedPerOutputOnlyWhenAsked) {
  ImuRecording rec;
  rec.gyr = {{0, Vec3::Zero()}, {10 * kMs, Vec3::Zero()}, {20 * kMs, Vec3::Zero()}};
  rec.mag = {{15 * kMs, Vec3(20, 0, 40)}};
  GyroIntegrator est(0);
  est.flag_mag_ = true;
  const std::vector<EstimateSample> out = replay(rec, est);
  ASSERT_EQ(out.size(), 3u);
  EXPECT_EQ(out[0].flags, 0u);
  EXPECT_EQ(out[1].flags, 0u);
  // The magnetometer's flag belongs to the interval (10, 20] ms although the later gyro step
  // cleared last_flags.
  EXPECT_EQ(out[2].flags, static_cast<std::uint32_t>(kFlagMagRejected));

  GyroIntegrator quiet(0);
  quiet.flag_mag_ = true;
  ReplayOptions options;
  options.record_flags = false;
  for (const EstimateSample& s : replay(rec, quiet, options)) EXPECT_EQ(s.flags, 0u);
}

TEST(Replay, CursorMatchesReplayAndEmptyRecordingsGiveNothing) {
  ImuRecording rec;
  for (int k = 0; k < 20; ++k) {
    rec.gyr.push_back({k * 10 * kMs, Vec3(0.1 * k, -0.05, 0.2)});
    rec.mag.push_back({k * 10 * kMs + 4 * kMs, Vec3(20, 0, 40)});
  }
  GyroIntegrator a(0);
  const std::vector<EstimateSample> all = replay(rec, a);
  GyroIntegrator b(0);
  ReplayCursor cursor(rec, b);
  EstimateSample s;
  std::size_t k = 0;
  while (cursor.next(s)) {
    ASSERT_LT(k, all.size());
    EXPECT_EQ(s.t_ns, all[k].t_ns);
    EXPECT_EQ(s.q_wb.coeffs(), all[k].q_wb.coeffs());
    ++k;
  }
  EXPECT_EQ(k, all.size());
  EXPECT_EQ(cursor.emitted(), all.size());
  EXPECT_FALSE(cursor.next(s));

  ImuRecording no_gyro;
  no_gyro.acc = {{0, Vec3(0, 0, -9.81)}};
  GyroIntegrator c(0);
  EXPECT_TRUE(replay(no_gyro, c).empty());
  EXPECT_TRUE(c.calls().empty());
}

// A turntable run on the gyro: rest, 180 °/s² ramp to 18 °/s about z, constant, ramp down, rest,
// with white noise (0.05 °/s per sample) and a constant bias.
ImuRecording turntable_gyro(const Vec3& bias, std::uint64_t seed) {
  sim::NormalGenerator rng(seed);
  ImuRecording rec;
  const double rate = 18.0 * kDegToRad;
  const double accel = 180.0 * kDegToRad;
  const double ramp = rate / accel;   // 0.1 s
  for (int k = 0; k < 50'000; ++k) {  // 500 s at 100 Hz
    const double t = 0.01 * k;
    double w = 0.0;
    if (t >= 100.0 && t < 100.0 + ramp) w = accel * (t - 100.0);
    if (t >= 100.0 + ramp && t < 320.0) w = rate;
    if (t >= 320.0 && t < 320.0 + ramp) w = rate - accel * (t - 320.0);
    // A 0.3 s knock at 400 s: shorter than the minimum duration.
    if (t >= 400.0 && t < 400.3) w = 5.0 * kDegToRad;
    const Vec3 noise(rng.normal(0, 0.05 * kDegToRad), rng.normal(0, 0.05 * kDegToRad),
                     rng.normal(0, 0.05 * kDegToRad));
    rec.gyr.push_back({s_to_ns(t), Vec3(0, 0, w) + bias + noise});
  }
  return rec;
}

TEST(DetectMotion, FindsTheTurntablePhaseAndDropsShortKnocks) {
  const Vec3 bias = Vec3(0.4, -0.3, 0.5) * kDegToRad;
  const ImuRecording rec = turntable_gyro(bias, 3);
  const std::vector<MotionInterval> motion = detect_motion(rec, 1.0 * kDegToRad, 1.0);
  ASSERT_EQ(motion.size(), 1u);
  // The smoothed rate crosses 1 °/s within the 0.1 s ramp, moved by at most half the window.
  EXPECT_NEAR(ns_to_s(motion[0].start_ns), 100.0, 0.1);
  EXPECT_NEAR(ns_to_s(motion[0].end_ns), 320.1, 0.1);

  // With the bias given explicitly, the same result; with the knock allowed, two intervals.
  const std::vector<MotionInterval> explicit_bias = detect_motion(rec, bias, 1.0 * kDegToRad, 1.0);
  ASSERT_EQ(explicit_bias.size(), 1u);
  EXPECT_EQ(explicit_bias[0].start_ns, motion[0].start_ns);
  EXPECT_EQ(explicit_bias[0].end_ns, motion[0].end_ns);
  const std::vector<MotionInterval> with_knock = detect_motion(rec, 1.0 * kDegToRad, 0.1);
  ASSERT_EQ(with_knock.size(), 2u);
  EXPECT_NEAR(ns_to_s(with_knock[1].start_ns), 400.0, 0.15);
  EXPECT_NEAR(ns_to_s(with_knock[1].end_ns), 400.3, 0.15);

  // A bias of 0.9 °/s is not mistaken for motion once it is estimated and removed.
  const ImuRecording biased = turntable_gyro(Vec3(0, 0, 0.9) * kDegToRad, 4);
  const std::vector<MotionInterval> biased_motion = detect_motion(biased, 1.0 * kDegToRad, 1.0);
  ASSERT_EQ(biased_motion.size(), 1u);
  EXPECT_NEAR(ns_to_s(biased_motion[0].start_ns), 100.0, 0.1);
  EXPECT_NEAR(ns_to_s(biased_motion[0].end_ns), 320.1, 0.1);
}

TEST(DetectMotion, RejectsBadArgumentsAndHandlesEmptyRecordings) {
  EXPECT_TRUE(detect_motion(ImuRecording{}, 0.01, 1.0).empty());
  EXPECT_THROW(detect_motion(ImuRecording{}, 0.0, 1.0), std::invalid_argument);
  EXPECT_THROW(detect_motion(ImuRecording{}, 0.01, -1.0), std::invalid_argument);
  EXPECT_THROW(detect_motion(ImuRecording{}, std::nan(""), 1.0), std::invalid_argument);
}

}  // namespace
}  // namespace imurig::est
