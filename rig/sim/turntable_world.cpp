#include "rig/sim/turntable_world.hpp"

#include <cmath>
#include <stdexcept>

#include "estimators/quaternion.hpp"

namespace imurig::sim {

Quat chip_up_mounting() {
  return Quat(0.0, 1.0, 0.0, 0.0);
}

Quat axis_tilt(double tilt_rad, double azimuth_rad) {
  const Vec3 axis(std::cos(azimuth_rad), std::sin(azimuth_rad), 0.0);
  return Quat(Eigen::AngleAxisd(tilt_rad, axis));
}

TurntableWorld::TurntableWorld(const WorldConfig& config, const TableAngleSource& source)
    : config_(config), source_(&source) {
  if (!std::isfinite(config_.radius_m) || config_.radius_m < 0.0)
    throw std::invalid_argument("WorldConfig.radius_m must be finite and >= 0");
  if (!is_unit(config_.q_table_sensor, 1e-9))
    throw std::invalid_argument("WorldConfig.q_table_sensor must be a unit quaternion");
  if (!is_unit(config_.q_world_table, 1e-9))
    throw std::invalid_argument("WorldConfig.q_world_table must be a unit quaternion");
  if (!config_.b0_world_uT.allFinite())
    throw std::invalid_argument("WorldConfig.b0_world_uT must be finite");
  if (!std::isfinite(config_.ripple_amplitude_rad) || !std::isfinite(config_.ripple_cycles_per_rev))
    throw std::invalid_argument("WorldConfig.ripple_* must be finite");
  if (!std::isfinite(config_.encoder_quantum_rad) || config_.encoder_quantum_rad < 0.0)
    throw std::invalid_argument("WorldConfig.encoder_quantum_rad must be finite and >= 0");
  config_.q_table_sensor.normalize();
  config_.q_world_table.normalize();
  r_world_table_ = config_.q_world_table.toRotationMatrix();
  r_table_sensor_ = config_.q_table_sensor.toRotationMatrix();
  axis_b_ = r_table_sensor_.transpose() * Vec3::UnitZ();
}

TableState TurntableWorld::table_state(double t_s) const {
  const TableState c = source_->state(t_s);
  const double amp = config_.ripple_amplitude_rad;
  if (amp == 0.0) return c;
  // θ_true = θ + A sin(kθ); chain rule for the rate and acceleration.
  const double k = config_.ripple_cycles_per_rev;
  const double s = std::sin(k * c.angle_rad);
  const double gain = 1.0 + amp * k * std::cos(k * c.angle_rad);
  TableState out;
  out.angle_rad = c.angle_rad + amp * s;
  out.rate_rad_s = c.rate_rad_s * gain;
  out.accel_rad_s2 = c.accel_rad_s2 * gain - amp * k * k * s * c.rate_rad_s * c.rate_rad_s;
  return out;
}

double TurntableWorld::read_back_angle_rad(double t_s) const {
  const double angle =
      config_.read_back_sees_ripple ? table_state(t_s).angle_rad : source_->state(t_s).angle_rad;
  const double q = config_.encoder_quantum_rad;
  return q > 0.0 ? q * std::round(angle / q) : angle;
}

WorldState TurntableWorld::state(double t_s) const {
  WorldState w;
  w.t_s = t_s;
  w.table = table_state(t_s);
  const double th = w.table.angle_rad;
  const double rate = w.table.rate_rad_s;
  const double acc = w.table.accel_rad_s2;

  // One sincos of the half angle serves the quaternion and (by the double-angle formulas) the
  // matrix.
  const double sh = std::sin(0.5 * th);
  const double ch = std::cos(0.5 * th);
  const double c = 1.0 - 2.0 * sh * sh;
  const double s = 2.0 * sh * ch;
  Mat3 rz;
  rz << c, -s, 0.0, s, c, 0.0, 0.0, 0.0, 1.0;
  const Mat3 r_world_turned = r_world_table_ * rz;

  const Quat q_turn(ch, 0.0, 0.0, sh);
  w.q_wb = (config_.q_world_table * q_turn * config_.q_table_sensor).normalized();

  // The axis is fixed in the turning table frame, so ω and ω̇ are along it in every frame.
  w.omega_b = rate * axis_b_;
  w.omega_dot_b = acc * axis_b_;

  // Point at radius r on a frame turning about z: a = θ̈ e_z × p + θ̇² e_z × (e_z × p), i.e.
  // tangential θ̈ r along +y_T and centripetal −θ̇² r along +x_T (towards the axis).
  const double r = config_.radius_m;
  const Vec3 p_turned(r, 0.0, 0.0);
  const Vec3 a_turned(-rate * rate * r, acc * r, 0.0);
  w.position_w = r_world_turned * p_turned;
  w.accel_w = r_world_turned * a_turned;

  const Mat3 r_wb = r_world_turned * r_table_sensor_;
  w.specific_force_b = r_wb.transpose() * (w.accel_w - gravity_world());
  w.field_b_uT = r_wb.transpose() * config_.b0_world_uT;
  return w;
}

}  // namespace imurig::sim
