// One property suite, stamped out for every registered estimator (manif-style): the same
// physical requirements hold for DCF, PCF and every ESKF. Data comes from the deterministic
// turntable + BNO055 simulator (paper profile), so every case is seeded and exact.
#include <gtest/gtest.h>

#include <cmath>
#include <limits>
#include <string>

#include "estimators/initialisation.hpp"
#include "estimators/quaternion.hpp"
#include "estimators/registry.hpp"
#include "estimators/replay.hpp"
#include "estimators/sensor_noise.hpp"
#include "rig/sim/normal.hpp"
#include "rig/sim/sim_profiles.hpp"
#include "rig/sim/simulated_run.hpp"

namespace imurig::est {
namespace {

using sim::ProfilePhase;

// A simulated run of the paper profile with the given phases and world tweaks.
sim::SimulatedRun simulate(std::vector<ProfilePhase> phases, double record_s, double radius_m,
                           const Vec3& gyro_bias_rad_s, std::uint64_t seed) {
  sim::SimConfig config = sim::make_sim_config(sim::SimProfile::kPaper);
  config.record_s = record_s;
  config.world.radius_m = radius_m;
  config.imu.gyro.turn_on_bias = gyro_bias_rad_s;
  const sim::ScriptedProfile profile(std::move(phases), config.table_accel_rad_s2);
  return sim::simulate_run(config, profile, seed);
}

const sim::SimulatedRun& rest_run() {
  static const sim::SimulatedRun run =
      simulate({ProfilePhase::rest(40.0)}, 40.0, 0.10, Vec3::Zero(), 11);
  return run;
}

// Index of the first truth/estimate sample at or after t_s.
std::size_t index_at(const sim::SimulatedRun& run, double t_s) {
  const std::int64_t t_ns = run.recording.gyr.front().t_ns + s_to_ns(t_s);
  std::size_t i = 0;
  while (i + 1 < run.truth.size() && run.truth[i].t_ns < t_ns) ++i;
  return i;
}

class EstimatorProperties : public ::testing::TestWithParam<std::string> {
 protected:
  std::unique_ptr<AttitudeEstimator> make() const { return make_estimator(GetParam()); }
};

TEST_P(EstimatorProperties, UnitNormThroughFastRotationAndRandomInput) {
  const sim::SimulatedRun run =
      simulate({ProfilePhase::rest(5.0), ProfilePhase::revolutions_at(360.0 * kDegToRad, 6.0)},
               15.0, 0.1, Vec3::Zero(), 3);
  auto estimator = make();
  estimator->reset(Quat::Identity(), Vec3::Zero());
  for (const EstimateSample& e : replay(run.recording, *estimator)) {
    ASSERT_TRUE(is_unit(e.q_wb, 1e-9)) << "t_ns " << e.t_ns;
  }
  // Arbitrary finite input of any magnitude keeps the quaternion unit.
  sim::NormalGenerator g(5);
  for (int i = 0; i < 2000; ++i) {
    const Vec3 v(g.normal(0, 20), g.normal(0, 20), g.normal(0, 20));
    switch (i % 3) {
      case 0:
        estimator->update_gyr(v, 0.01 * (1.0 + g.uniform()));
        break;
      case 1:
        estimator->update_acc(v);
        break;
      default:
        estimator->update_mag(v);
        break;
    }
    ASSERT_TRUE(is_unit(estimator->attitude(), 1e-9)) << "step " << i;
    ASSERT_TRUE(estimator->gyro_bias().allFinite()) << "step " << i;
  }
}

// Runs `estimator` from q0 on the rest recording and returns the error after 30 s (deg).
double error_after_30s(AttitudeEstimator& estimator, const Quat& q0) {
  const sim::SimulatedRun& run = rest_run();
  estimator.reset(q0, Vec3::Zero());
  const std::vector<EstimateSample> out = replay(run.recording, estimator);
  const std::size_t i = index_at(run, 30.0);
  return attitude_angle(out[i].q_wb, run.truth[i].q_wb) * kRadToDeg;
}

TEST_P(EstimatorProperties, ConvergesAtRestFromHundredRandomAttitudes) {
  sim::NormalGenerator g(2024);
  auto estimator = make();
  double worst = 0.0;
  for (int k = 0; k < 100; ++k) {
    Quat q(g.standard_normal(), g.standard_normal(), g.standard_normal(), g.standard_normal());
    q.normalize();
    worst = std::max(worst, error_after_30s(*estimator, q));
  }
  EXPECT_LE(worst, 1.0) << "worst error after 30 s at rest, deg";
}

TEST_P(EstimatorProperties, ConvergesAtRestFrom179Point9DegreesAway) {
  const Quat q_true = rest_run().truth.front().q_wb;
  auto estimator = make();
  for (const Vec3& axis : {Vec3(1, 0, 0), Vec3(0, 1, 0), Vec3(0, 0, 1), Vec3(1, 1, 1)}) {
    const Quat q0 = q_true * quat_exp(axis.normalized() * (179.9 * kDegToRad));
    EXPECT_LE(error_after_30s(*estimator, q0), 1.0) << "axis " << axis.transpose();
  }
}

TEST_P(EstimatorProperties, TracksNinetyDegreesPerSecondAtTheAxis) {
  // r = 0: no centripetal acceleration; the filters only have to follow the rotation.
  const sim::SimulatedRun run =
      simulate({ProfilePhase::rest(60.0), ProfilePhase::revolutions_at(90.0 * kDegToRad, 20.0)},
               150.0, 0.0, Vec3::Zero(), 4);
  auto estimator = make();
  const InitialState init =
      initial_state(run.recording, InitMode::kAligned, Vec3(5.0, 8.0, 18.5), 60.0);
  estimator->reset(init.q_wb, init.gyro_bias_rad_s);
  const std::vector<EstimateSample> out = replay(run.recording, *estimator);
  double sum_sq = 0.0;
  std::size_t n = 0;
  for (std::size_t i = 0; i < out.size(); ++i) {
    if (!run.truth[i].in_motion) continue;
    const double e = attitude_angle(out[i].q_wb, run.truth[i].q_wb) * kRadToDeg;
    sum_sq += e * e;
    ++n;
  }
  ASSERT_GT(n, 7000u);
  EXPECT_LE(std::sqrt(sum_sq / static_cast<double>(n)), 0.5) << "total RMS during rotation, deg";
}

TEST_P(EstimatorProperties, LearnsGyroBiasWithinSixtySecondsAtRest) {
  const Vec3 bias = Vec3(0.3, -0.2, 0.25) * kDegToRad;
  const sim::SimulatedRun run = simulate({ProfilePhase::rest(70.0)}, 70.0, 0.1, bias, 6);
  auto estimator = make();
  estimator->reset(run.truth.front().q_wb, Vec3::Zero());
  const std::vector<EstimateSample> out = replay(run.recording, *estimator);
  const std::size_t i = index_at(run, 60.0);
  const Vec3 error_dps = (out[i].gyro_bias - run.truth[i].gyro_bias_b) * kRadToDeg;
  EXPECT_LE(error_dps.cwiseAbs().maxCoeff(), 0.05) << "bias error °/s: " << error_dps.transpose();
}

TEST_P(EstimatorProperties, RejectsAndFlagsBadInput) {
  const double nan = std::numeric_limits<double>::quiet_NaN();
  const double inf = std::numeric_limits<double>::infinity();
  auto estimator = make();
  const Quat q0 = from_euler_zyx(0.3, 0.1, kPi);
  estimator->reset(q0, Vec3::Zero());
  estimator->update_acc(Vec3(0, 0, kGravity));  // one good sample so later ones have context

  struct Case {
    const char* what;
    std::uint32_t flag;
    void (*feed)(AttitudeEstimator&, double, double);
  };
  const Case cases[] = {
      {"NaN gyro", kFlagNonFinite,
       [](AttitudeEstimator& e, double n, double) { e.update_gyr(Vec3(n, 0, 0), 0.01); }},
      {"inf gyro", kFlagNonFinite,
       [](AttitudeEstimator& e, double, double i) { e.update_gyr(Vec3(0, i, 0), 0.01); }},
      {"dt = 0", kFlagBadTimeStep,
       [](AttitudeEstimator& e, double, double) { e.update_gyr(Vec3(0.1, 0, 0), 0.0); }},
      {"dt < 0", kFlagBadTimeStep,
       [](AttitudeEstimator& e, double, double) { e.update_gyr(Vec3(0.1, 0, 0), -0.01); }},
      {"dt NaN", kFlagBadTimeStep,
       [](AttitudeEstimator& e, double n, double) { e.update_gyr(Vec3(0.1, 0, 0), n); }},
      {"NaN accelerometer", kFlagNonFinite,
       [](AttitudeEstimator& e, double n, double) { e.update_acc(Vec3(0, n, 9.81)); }},
      {"zero accelerometer", kFlagZeroVector,
       [](AttitudeEstimator& e, double, double) { e.update_acc(Vec3::Zero()); }},
      {"NaN magnetometer", kFlagNonFinite,
       [](AttitudeEstimator& e, double n, double) { e.update_mag(Vec3(n, 1, 1)); }},
      {"zero magnetometer", kFlagZeroVector,
       [](AttitudeEstimator& e, double, double) { e.update_mag(Vec3::Zero()); }},
  };
  for (const Case& c : cases) {
    const Quat before = estimator->attitude();
    const Vec3 bias_before = estimator->gyro_bias();
    c.feed(*estimator, nan, inf);
    EXPECT_TRUE(estimator->diagnostics().last_flags & c.flag) << c.what;
    EXPECT_TRUE(estimator->diagnostics().sticky_flags & c.flag) << c.what;
    EXPECT_EQ(estimator->attitude().coeffs(), before.coeffs()) << c.what << " changed the attitude";
    EXPECT_EQ(estimator->gyro_bias(), bias_before) << c.what << " changed the bias";
  }
  const Diagnostics& d = estimator->diagnostics();
  EXPECT_EQ(d.rejected_gyr, 5u);
  EXPECT_EQ(d.rejected_acc, 2u);
  EXPECT_EQ(d.rejected_mag, 2u);
}

TEST_P(EstimatorProperties, ClipsSaturatedGyroAndRaisesUncertainty) {
  const double range = kGyroRangeRadS;
  auto saturating = make();
  auto reference = make();
  const Quat q0 = from_euler_zyx(0.0, 0.0, kPi);
  saturating->reset(q0, Vec3::Zero());
  reference->reset(q0, Vec3::Zero());
  const double dt = 0.01;
  saturating->update_gyr(Vec3(0, 0, 1.4 * range), dt);  // 700 °/s: beyond ±500 °/s
  // Just inside the range: not saturated, and what clipping should integrate.
  reference->update_gyr(Vec3(0, 0, range - 1e-9), dt);

  const Diagnostics& d = saturating->diagnostics();
  EXPECT_TRUE(d.last_flags & kFlagGyroSaturated);
  EXPECT_EQ(d.saturated_gyr, 1u);
  EXPECT_EQ(d.rejected_gyr, 0u) << "a saturated sample is clipped, not dropped";
  EXPECT_EQ(d.gyr_samples, 1u);
  EXPECT_LT(attitude_angle(saturating->attitude(), reference->attitude()), 1e-10)
      << "integrated at the clipped rate";
  EXPECT_NEAR(attitude_angle(saturating->attitude(), q0), range * dt, 1e-9);

  EXPECT_FALSE(reference->diagnostics().sticky_flags & kFlagGyroSaturated);
  const auto p_sat = saturating->attitude_covariance();
  const auto p_ref = reference->attitude_covariance();
  ASSERT_EQ(p_sat.has_value(), p_ref.has_value());
  if (p_sat) {
    EXPECT_GT(p_sat->trace(), p_ref->trace()) << "covariance inflated";
  }
}

std::vector<std::string> all_estimators() {
  std::vector<std::string> names;
  for (std::string_view n : estimator_names()) names.emplace_back(n);
  return names;
}

std::string test_name(const ::testing::TestParamInfo<std::string>& param) {
  std::string s = param.param;
  for (char& c : s) c = (c == '-') ? '_' : c;
  return s;
}

INSTANTIATE_TEST_SUITE_P(AllEstimators, EstimatorProperties, ::testing::ValuesIn(all_estimators()),
                         test_name);

}  // namespace
}  // namespace imurig::est
