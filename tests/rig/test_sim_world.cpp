#include <gtest/gtest.h>

#include <cmath>
#include <stdexcept>

#include "estimators/quaternion.hpp"
#include "rig/sim/table_profile.hpp"
#include "rig/sim/turntable_world.hpp"
#include "tests/rig/sim_test_support.hpp"

namespace imurig::sim {
namespace {

using test::kTableAccel;

ScriptedProfile cruise_profile(double rate_rad_s) {
  return ScriptedProfile({ProfilePhase::rest(1.0), ProfilePhase::rotate_for(rate_rad_s, 20.0)},
                         kTableAccel);
}

TEST(SimWorld, RestSpecificForceIsMinusRtG) {
  const ScriptedProfile p = cruise_profile(kPi);
  const TurntableWorld world(WorldConfig{}, p);
  const WorldState w = world.state(0.5);
  const Mat3 r = w.q_wb.toRotationMatrix();
  // Convention: at rest f_B = −Rᵀ g_W, â = −Rᵀ e3; chip up reads +g on sensor z.
  EXPECT_LT((w.specific_force_b - (-r.transpose() * gravity_world())).norm(), 1e-14);
  EXPECT_LT((w.specific_force_b - Vec3(0.0, 0.0, kGravity)).norm(), 1e-14);
  EXPECT_LT((w.specific_force_b.normalized() - (-r.transpose() * Vec3::UnitZ())).norm(), 1e-15);
  EXPECT_LT(w.omega_b.norm(), 1e-15);
  EXPECT_LT(w.accel_w.norm(), 1e-15);
  // Chip up is roll 180° in NED.
  EXPECT_NEAR(std::abs(euler_zyx(w.q_wb).z()), kPi, 1e-12);
  // Field: B_B = Rᵀ B0, norm preserved.
  EXPECT_LT((w.field_b_uT - r.transpose() * Vec3(5.0, 8.0, 18.5)).norm(), 1e-13);
}

TEST(SimWorld, CruiseCentripetalAndBodyRate) {
  const double rate = 270.0 * kDegToRad;
  const ScriptedProfile p = cruise_profile(rate);
  WorldConfig cfg;
  cfg.radius_m = 0.10;
  const TurntableWorld world(cfg, p);
  for (double t : {5.0, 7.3, 12.9}) {
    const WorldState w = world.state(t);
    ASSERT_DOUBLE_EQ(w.table.rate_rad_s, rate);
    ASSERT_EQ(w.table.accel_rad_s2, 0.0);
    // |a_W| = ω² r, pointing from the sensor to the axis.
    EXPECT_NEAR(w.accel_w.norm(), rate * rate * 0.10, 1e-12);
    EXPECT_LT((w.accel_w.normalized() + w.position_w.normalized()).norm(), 1e-12);
    // f_B − (−Rᵀ g) = Rᵀ a_W; for chip up with x radially outward it is −ω² r along sensor x.
    const Mat3 r = w.q_wb.toRotationMatrix();
    const Vec3 lin = w.specific_force_b + r.transpose() * gravity_world();
    EXPECT_LT((lin - Vec3(-rate * rate * 0.10, 0.0, 0.0)).norm(), 1e-12);
    // Body rate: the table rate about the body axis aligned with the table axis (sensor −z).
    const Vec3 axis_b = r.transpose() * Vec3::UnitZ();
    EXPECT_NEAR(w.omega_b.dot(axis_b), rate, 1e-12);
    EXPECT_LT((w.omega_b - Vec3(0.0, 0.0, -rate)).norm(), 1e-12);
    // Positive rate increases heading.
    EXPECT_NEAR(std::remainder(euler_zyx(w.q_wb).x() - w.table.angle_rad, 2.0 * kPi), 0.0, 1e-9);
  }
}

TEST(SimWorld, TangentialAccelerationDuringRamp) {
  const ScriptedProfile p = cruise_profile(kPi);
  const TurntableWorld world(WorldConfig{}, p);
  const WorldState w = world.state(1.2);  // ramping up at 180 °/s²
  ASSERT_DOUBLE_EQ(w.table.accel_rad_s2, kTableAccel);
  const double tangential = w.accel_w.dot(Vec3::UnitZ().cross(w.position_w).normalized());
  EXPECT_NEAR(tangential, kTableAccel * 0.10, 1e-12);
  EXPECT_NEAR(-w.accel_w.dot(w.position_w.normalized()),
              w.table.rate_rad_s * w.table.rate_rad_s * 0.10, 1e-12);
  EXPECT_LT((w.omega_dot_b - Vec3(0.0, 0.0, -kTableAccel)).norm(), 1e-12);
}

// Finite differences of the analytic truth: attitude vs body rate, position vs acceleration,
// with a tilted axis, an arbitrary mounting and speed ripple.
TEST(SimWorld, KinematicsConsistentUnderTiltMountingAndRipple) {
  const ScriptedProfile p({ProfilePhase::rest(0.5), ProfilePhase::rotate_for(2.0, 10.0)},
                          kTableAccel);
  WorldConfig cfg;
  cfg.radius_m = 0.13;
  cfg.q_table_sensor = from_euler_zyx(0.3, -0.2, 2.9);
  cfg.q_world_table = axis_tilt(0.5 * kDegToRad, 1.0);
  cfg.ripple_amplitude_rad = 0.01;
  cfg.ripple_cycles_per_rev = 3.0;
  const TurntableWorld world(cfg, p);
  const double h = 1e-4;
  for (double t : {0.7, 1.3, 4.0, 9.1, 10.45}) {
    const WorldState w = world.state(t);
    const WorldState wp = world.state(t + h);
    const WorldState wm = world.state(t - h);
    // q(t+h) ≈ q(t−h) ⊗ Exp(ω(t)·2h) (body-frame rate, Solà eq. 213 with ω at the midpoint).
    const Vec3 omega_fd = quat_log(wm.q_wb.conjugate() * wp.q_wb) / (2 * h);
    EXPECT_LT((omega_fd - w.omega_b).norm(), 1e-6) << t;
    const Vec3 omega_dot_fd = (wp.omega_b - wm.omega_b) / (2 * h);
    EXPECT_LT((omega_dot_fd - w.omega_dot_b).norm(), 1e-5) << t;
    const Vec3 acc_fd = (wp.position_w - 2.0 * w.position_w + wm.position_w) / (h * h);
    EXPECT_LT((acc_fd - w.accel_w).norm(), 1e-4) << t;
    // Ripple derivatives.
    EXPECT_NEAR((wp.table.angle_rad - wm.table.angle_rad) / (2 * h), w.table.rate_rad_s, 1e-6);
    EXPECT_NEAR((wp.table.rate_rad_s - wm.table.rate_rad_s) / (2 * h), w.table.accel_rad_s2, 1e-5);
    // Specific force is Rᵀ(a − g).
    const Mat3 r = w.q_wb.toRotationMatrix();
    EXPECT_LT((w.specific_force_b - r.transpose() * (w.accel_w - gravity_world())).norm(), 1e-12);
  }
}

TEST(SimWorld, TiltedAxisTiltsGravity) {
  const ScriptedProfile p = cruise_profile(kPi);
  WorldConfig cfg;
  cfg.q_world_table = axis_tilt(0.2 * kDegToRad, 0.0);
  const TurntableWorld world(cfg, p);
  const WorldState w = world.state(0.1);
  const double angle = std::acos(w.specific_force_b.normalized().dot(Vec3::UnitZ()));
  EXPECT_NEAR(angle, 0.2 * kDegToRad, 1e-12);
  EXPECT_NEAR(w.specific_force_b.norm(), kGravity, 1e-12);
}

TEST(SimWorld, RippleAndEncoderReadBack) {
  const ScriptedProfile p = cruise_profile(kPi);
  WorldConfig cfg;
  cfg.ripple_amplitude_rad = 0.001;
  cfg.encoder_quantum_rad = 1e-5;
  const TurntableWorld world(cfg, p);
  for (double t : {0.3, 2.0, 6.66, 15.0}) {
    const double commanded = p.state(t).angle_rad;
    const double truth = world.table_state(t).angle_rad;
    EXPECT_NEAR(truth - commanded, 0.001 * std::sin(commanded), 1e-13);
    const double rb = world.read_back_angle_rad(t);
    EXPECT_NEAR(rb / 1e-5, std::round(rb / 1e-5), 1e-6);
    EXPECT_LE(std::abs(rb - commanded), 0.5e-5 + 1e-12);  // motor-side count: no ripple
  }
  cfg.read_back_sees_ripple = true;
  const TurntableWorld world2(cfg, p);
  EXPECT_LE(std::abs(world2.read_back_angle_rad(6.66) - world2.table_state(6.66).angle_rad),
            0.5e-5 + 1e-12);
}

TEST(SimWorld, InvalidConfigThrows) {
  const ScriptedProfile p = cruise_profile(kPi);
  WorldConfig cfg;
  cfg.radius_m = -1.0;
  EXPECT_THROW(TurntableWorld(cfg, p), std::invalid_argument);
  cfg = WorldConfig{};
  cfg.q_table_sensor = Quat(2.0, 0.0, 0.0, 0.0);
  EXPECT_THROW(TurntableWorld(cfg, p), std::invalid_argument);
}

}  // namespace
}  // namespace imurig::sim
