// Rigid-body truth of a sensor on a turntable: attitude, body rate and angular acceleration,
// specific force (centripetal and tangential acceleration are real), magnetic field in the sensor
// frame, all analytic at any world time t (docs/simulation.md, "The world").
//
// Frames. World W: NED, g_W = [0, 0, +g]. Table T: origin on the axis, z_T along the axis (down,
// up to the optional tilt q_world_table), turned by the table angle θ about z_T. The sensor sits
// at p_T = [r, 0, 0] in the turning table frame; its frame S is fixed to the table by
// q_table_sensor. Hence q_wb = q_world_table ⊗ q_z(θ) ⊗ q_table_sensor.
//
// Default mounting "chip up": sensor x = table x (radially outward), sensor y = −table y (against
// the direction of positive rotation), sensor z = −table z (up). That is a 180° roll, so at rest
// the accelerometer reads f_B = [0, 0, +g] and a positive table rate reads −θ̇ on gyro z.
#pragma once

#include "estimators/types.hpp"
#include "rig/sim/table_profile.hpp"

namespace imurig::sim {

/// q_table_sensor of a chip lying face up on the table, x radially outward: roll 180° about x.
Quat chip_up_mounting();

/// q_world_table of a table axis tilted by `tilt_rad` about the horizontal world direction at
/// azimuth `azimuth_rad` (from north towards east).
Quat axis_tilt(double tilt_rad, double azimuth_rad);

struct WorldConfig {
  double radius_m = 0.10;                    // distance of the sensor from the axis (assumption)
  Quat q_table_sensor = chip_up_mounting();  // mounting rotation, sensor → table
  Quat q_world_table = Quat::Identity();     // fixed tilt of the table axis, table → world
  Vec3 b0_world_uT = Vec3(5.0, 8.0, 18.5);   // Earth field in NED, µT (the paper's B0)
  // Speed ripple: the true angle is θ + A·sin(k·θ) for the commanded θ (periodic gear error).
  double ripple_amplitude_rad = 0.0;   // A
  double ripple_cycles_per_rev = 1.0;  // k
  // Read-back of the table's encoder: rounded to this step (0: exact), and seeing the ripple or
  // not (an encoder on the motor side does not see the gear's periodic error).
  double encoder_quantum_rad = 0.0;
  bool read_back_sees_ripple = false;
};

/// Everything true about the sensor at one world instant.
struct WorldState {
  double t_s = 0.0;
  TableState table;                      // true table angle, rate, acceleration (ripple included)
  Quat q_wb = Quat::Identity();          // sensor attitude, body → world
  Vec3 omega_b = Vec3::Zero();           // body angular rate, rad/s
  Vec3 omega_dot_b = Vec3::Zero();       // body angular acceleration, rad/s²
  Vec3 position_w = Vec3::Zero();        // sensor position relative to the axis origin, m
  Vec3 accel_w = Vec3::Zero();           // true container-frame acceleration a_W, m/s²
  Vec3 specific_force_b = Vec3::Zero();  // f_B = Rᵀ (a_W − g_W), m/s²
  Vec3 field_b_uT = Vec3::Zero();        // B_B = Rᵀ B0, µT
};

class TurntableWorld {
 public:
  /// Keeps a reference to `source`, which must outlive the world. Throws std::invalid_argument
  /// on a non-finite or negative radius, non-unit quaternions or a negative encoder step.
  TurntableWorld(const WorldConfig& config, const TableAngleSource& source);

  /// Full truth at world time t_s. Never throws, never allocates.
  WorldState state(double t_s) const;

  /// True table motion (commanded profile plus ripple) at t_s.
  TableState table_state(double t_s) const;

  /// What the table's encoder reports at t_s: the commanded (or, with read_back_sees_ripple,
  /// the true) angle rounded to encoder_quantum_rad.
  double read_back_angle_rad(double t_s) const;

  const WorldConfig& config() const { return config_; }
  const TableAngleSource& source() const { return *source_; }

 private:
  WorldConfig config_;
  const TableAngleSource* source_;
  Mat3 r_world_table_;   // tilt
  Mat3 r_table_sensor_;  // mounting
  Vec3 axis_b_;          // table axis z_T in the sensor frame
};

}  // namespace imurig::sim
