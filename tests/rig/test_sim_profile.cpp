#include <gtest/gtest.h>

#include <cmath>
#include <stdexcept>

#include "rig/sim/sim_profiles.hpp"
#include "rig/sim/table_profile.hpp"
#include "tests/rig/sim_test_support.hpp"

namespace imurig::sim {
namespace {

using test::kTableAccel;

constexpr double kTwoPi = 2.0 * kPi;

TEST(SimProfile, RevolutionsPhaseEndsExactlyAtNTurns) {
  for (const Scenario& sc : paper_scenarios()) {
    const ScriptedProfile p = paper_scenario_profile(sc.rate_dps, sc.revolutions);
    ASSERT_EQ(p.phases().size(), 3u);
    const double end = p.phase_end_s(1);
    // Bit-exact: the end angle is set, not integrated.
    EXPECT_EQ(p.phase_end_angle_rad(1), sc.revolutions * kTwoPi) << "scenario " << sc.id;
    EXPECT_EQ(p.state(end).angle_rad, sc.revolutions * kTwoPi) << "scenario " << sc.id;
    EXPECT_EQ(p.state(end + 1.0).angle_rad, sc.revolutions * kTwoPi);
    EXPECT_EQ(p.state(p.duration_s() + 50.0).angle_rad, sc.revolutions * kTwoPi);
    // Just before the end the angle is within a hair of it (continuous, rate → 0).
    EXPECT_NEAR(p.state(end - 1e-6).angle_rad, sc.revolutions * kTwoPi, 1e-9);
    // Timing: motion after 100 s, total = N·360/ω + ω/a (ramps add ω/a in total).
    const double rate = sc.rate_dps * kDegToRad;
    EXPECT_DOUBLE_EQ(p.motion_start_s(), 100.0);
    EXPECT_NEAR(p.motion_end_s() - p.motion_start_s(),
                sc.revolutions * 360.0 / sc.rate_dps + rate / kTableAccel, 1e-9);
    EXPECT_NEAR(p.duration_s(), 600.0, 1e-9);
  }
}

TEST(SimProfile, RatesAndAccelerationsWithinLimitsAndAngleContinuous) {
  const ScriptedProfile p(
      {ProfilePhase::rest(2.0), ProfilePhase::revolutions_at(kPi, 3.0),
       ProfilePhase::rotate_for(-2.0 * kPi, 4.0), ProfilePhase::rest(1.0),
       ProfilePhase::revolutions_at(-0.5 * kPi, 0.01), ProfilePhase::rotate_for(6.0, 0.5)},
      kTableAccel);
  const double max_rate = 2.0 * kPi;
  const double dt = 1e-4;
  TableState prev = p.state(-1.0);
  for (double t = -1.0 + dt; t < p.duration_s() + 1.0; t += dt) {
    const TableState s = p.state(t);
    ASSERT_LE(std::abs(s.rate_rad_s), max_rate * (1.0 + 1e-12)) << "t = " << t;
    ASSERT_LE(std::abs(s.accel_rad_s2), kTableAccel * (1.0 + 1e-12)) << "t = " << t;
    // Continuity of angle and rate: the step is bounded by the limits.
    ASSERT_LE(std::abs(s.angle_rad - prev.angle_rad), max_rate * dt * (1.0 + 1e-9) + 1e-12)
        << "t = " << t;
    ASSERT_LE(std::abs(s.rate_rad_s - prev.rate_rad_s), kTableAccel * dt * (1.0 + 1e-9) + 1e-12)
        << "t = " << t;
    prev = s;
  }
}

TEST(SimProfile, ContinuousAcrossPieceBoundariesAndDerivativesConsistent) {
  const ScriptedProfile p({ProfilePhase::rest(1.0), ProfilePhase::revolutions_at(kPi / 2, 2.0)},
                          kTableAccel);
  // Pieces: ramp [1, 1.5], cruise, ramp down. Check left/right limits at every boundary.
  const double ramp = (kPi / 2) / kTableAccel;
  const double cruise = (4.0 * kPi - (kPi / 2) * ramp) / (kPi / 2);
  for (double tb : {1.0, 1.0 + ramp, 1.0 + ramp + cruise, 1.0 + 2 * ramp + cruise}) {
    const TableState l = p.state(tb - 1e-9);
    const TableState r = p.state(tb + 1e-9);
    EXPECT_NEAR(l.angle_rad, r.angle_rad, 1e-8) << tb;
    EXPECT_NEAR(l.rate_rad_s, r.rate_rad_s, 1e-8) << tb;
  }
  // Central differences of the analytic angle match the analytic rate and acceleration.
  const double h = 1e-4;
  for (double t = 0.5; t < p.duration_s() + 0.5; t += 0.0373) {
    const TableState s = p.state(t);
    const double d1 = (p.state(t + h).angle_rad - p.state(t - h).angle_rad) / (2 * h);
    EXPECT_NEAR(d1, s.rate_rad_s, 1e-6 + kTableAccel * h) << t;
    const double d2 = (p.state(t + h).rate_rad_s - p.state(t - h).rate_rad_s) / (2 * h);
    // Away from kinks the rate's derivative is the acceleration.
    const bool near_kink = std::abs(t - 1.0) < h || std::abs(t - 1.0 - ramp) < h ||
                           std::abs(t - 1.0 - ramp - cruise) < h ||
                           std::abs(t - 1.0 - 2 * ramp - cruise) < h;
    if (!near_kink) {
      EXPECT_NEAR(d2, s.accel_rad_s2, 1e-6) << t;
    }
  }
}

TEST(SimProfile, TriangularWhenTooShortToReachRate) {
  // 0.01 rev at 360 °/s: the rate cannot be reached within the acceleration limit.
  const ScriptedProfile p({ProfilePhase::revolutions_at(2.0 * kPi, 0.01)}, kTableAccel);
  const double angle = 0.01 * kTwoPi;
  const double peak = std::sqrt(angle * kTableAccel);
  EXPECT_NEAR(p.state(p.motion_end_s() / 2).rate_rad_s, peak, 1e-12);
  EXPECT_EQ(p.state(p.motion_end_s()).angle_rad, angle);
  EXPECT_NEAR(p.motion_end_s(), 2.0 * peak / kTableAccel, 1e-12);
}

TEST(SimProfile, DurationPhaseIncludesRamps) {
  const ScriptedProfile p({ProfilePhase::rotate_for(-kPi, 10.0)}, kTableAccel);
  EXPECT_DOUBLE_EQ(p.duration_s(), 10.0);
  EXPECT_NEAR(p.motion_end_s(), 10.0, 1e-12);
  // Turned angle = rate·(T − ramp) for a trapezoid.
  const double ramp = kPi / kTableAccel;
  EXPECT_NEAR(p.state(10.0).angle_rad, -kPi * (10.0 - ramp), 1e-12);
  EXPECT_NEAR(p.state(5.0).rate_rad_s, -kPi, 1e-15);
  // Triangle when shorter than both ramps.
  const ScriptedProfile q({ProfilePhase::rotate_for(kPi, 0.4)}, kTableAccel);
  EXPECT_NEAR(q.state(0.2).rate_rad_s, kTableAccel * 0.2, 1e-12);
}

TEST(SimProfile, InitialAngleAndNoMotion) {
  const ScriptedProfile p({ProfilePhase::rest(5.0)}, kTableAccel, 1.25);
  EXPECT_EQ(p.state(-3.0).angle_rad, 1.25);
  EXPECT_EQ(p.state(3.0).angle_rad, 1.25);
  EXPECT_EQ(p.state(3.0).rate_rad_s, 0.0);
  EXPECT_EQ(p.motion_start_s(), 0.0);
  EXPECT_EQ(p.motion_end_s(), 0.0);
  EXPECT_EQ(p.duration_s(), 5.0);
}

TEST(SimProfile, InvalidPhasesThrowNamingThePhase) {
  try {
    ScriptedProfile({ProfilePhase::rest(1.0), ProfilePhase::revolutions_at(0.0, 3.0)});
    FAIL() << "expected a throw";
  } catch (const std::invalid_argument& e) {
    EXPECT_NE(std::string(e.what()).find("phase 1"), std::string::npos) << e.what();
    EXPECT_NE(std::string(e.what()).find("rate_rad_s"), std::string::npos) << e.what();
  }
  EXPECT_THROW(ScriptedProfile({ProfilePhase::revolutions_at(1.0, -2.0)}), std::invalid_argument);
  EXPECT_THROW(ScriptedProfile({ProfilePhase::rest(-1.0)}), std::invalid_argument);
  EXPECT_THROW(ScriptedProfile({ProfilePhase::rotate_for(1.0, 0.0)}), std::invalid_argument);
  EXPECT_THROW(ScriptedProfile({}, 0.0), std::invalid_argument);
  // 360 °/s × 220 rev takes 222 s: does not fit 100 s rest + 200 s record.
  EXPECT_THROW(paper_scenario_profile(360.0, 220.0, 100.0, 300.0), std::invalid_argument);
}

}  // namespace
}  // namespace imurig::sim
