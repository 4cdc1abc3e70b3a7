// Table angle as a function of world time: the pluggable source of the turntable's motion.
// `ScriptedProfile` is the analytic, closed-form profile of a phase list (trapezoidal velocity
// under an acceleration limit); the simulated Zaber turntable plugs in through the same interface.
// Rotation is about the table axis, world +z (NED down), so a positive rate increases heading.
#pragma once

#include <cstddef>
#include <vector>

#include "estimators/types.hpp"

namespace imurig::sim {

/// Angle, rate and angular acceleration of the table about its axis at one instant.
struct TableState {
  double angle_rad = 0.0;
  double rate_rad_s = 0.0;
  double accel_rad_s2 = 0.0;
};

/// Source of the table's motion. Implementations are deterministic and may be queried at any
/// time in any order (the simulator asks for delayed magnetometer instants too).
class TableAngleSource {
 public:
  virtual ~TableAngleSource() = default;

  /// Table state at world time t_s (seconds). Before the first and after the last motion the
  /// table is at rest.
  virtual TableState state(double t_s) const = 0;

  /// World time at which the table first leaves rest, and at which it last comes to rest
  /// (both 0 when the source never moves).
  virtual double motion_start_s() const = 0;
  virtual double motion_end_s() const = 0;
};

/// One phase of a scripted turntable sequence. Every rotating phase starts and ends at rest,
/// which is what the Zaber stage does for `move rel` and for `move vel` followed by `stop`.
struct ProfilePhase {
  enum class Kind {
    kRest,         // hold still for duration_s
    kRevolutions,  // turn exactly revolutions·2π (direction = sign of rate_rad_s)
    kDuration,     // rotate for duration_s in total, ramps included
  };
  Kind kind = Kind::kRest;
  double rate_rad_s = 0.0;   // signed cruise rate of a rotating phase
  double revolutions = 0.0;  // kRevolutions: number of turns, > 0
  double duration_s = 0.0;   // kRest, kDuration: phase length including ramps, >= 0

  static ProfilePhase rest(double duration_s);
  static ProfilePhase revolutions_at(double rate_rad_s, double revolutions);
  static ProfilePhase rotate_for(double rate_rad_s, double duration_s);
};

/// Closed-form profile of a phase list: each rotating phase is a trapezoid in rate (ramp at the
/// acceleration limit, cruise, ramp down), or a triangle when it is too short to reach its
/// rate. A revolutions phase adjusts its cruise time so that, ramps included, it turns exactly
/// N·2π. The angle is piecewise quadratic in t, so state() is exact at any instant.
class ScriptedProfile final : public TableAngleSource {
 public:
  /// Throws std::invalid_argument naming the offending phase index and field.
  explicit ScriptedProfile(std::vector<ProfilePhase> phases,
                           double accel_limit_rad_s2 = 180.0 * kDegToRad,
                           double initial_angle_rad = 0.0);

  TableState state(double t_s) const override;
  double motion_start_s() const override { return motion_start_s_; }
  double motion_end_s() const override { return motion_end_s_; }

  /// Sum of all phase durations (the profile starts at t = 0).
  double duration_s() const { return phase_bounds_s_.back(); }
  double accel_limit_rad_s2() const { return accel_limit_rad_s2_; }
  const std::vector<ProfilePhase>& phases() const { return phases_; }
  double phase_start_s(std::size_t i) const { return phase_bounds_s_.at(i); }
  double phase_end_s(std::size_t i) const { return phase_bounds_s_.at(i + 1); }
  /// Table angle at the end of phase i; for a revolutions phase exactly start + N·2π.
  double phase_end_angle_rad(std::size_t i) const { return phase_end_angle_rad_.at(i); }

  /// Duration of a phase (ramps included) under acceleration limit `accel_rad_s2`.
  static double phase_duration_s(const ProfilePhase& phase, double accel_rad_s2);

 private:
  // One constant-acceleration piece. Both end points are stored and the angle is evaluated from
  // the nearer one, so adjacent pieces meet exactly and a phase ends exactly at its end angle.
  struct Segment {
    double t0, t1;
    double angle0, rate0;
    double angle1, rate1;
    double accel;
  };

  void append_rotation(double t_start, double angle_start, double sign, double peak_rate,
                       double ramp_s, double cruise_s, double angle_end);

  std::vector<ProfilePhase> phases_;
  double accel_limit_rad_s2_;
  double initial_angle_rad_;
  std::vector<Segment> segments_;  // moving pieces only, in time order
  std::vector<double> phase_bounds_s_;
  std::vector<double> phase_end_angle_rad_;
  double motion_start_s_ = 0.0;
  double motion_end_s_ = 0.0;
};

/// The paper's run: rest `rest_before_s`, turn `revolutions` at `rate_dps`, rest until
/// `record_s` (Table 4; motion after ~100 s in a 10 min record). Degrees at this edge only.
/// Throws std::invalid_argument when the motion does not fit into record_s.
ScriptedProfile paper_scenario_profile(double rate_dps, double revolutions,
                                       double rest_before_s = 100.0, double record_s = 600.0,
                                       double accel_dps2 = 180.0);

}  // namespace imurig::sim
