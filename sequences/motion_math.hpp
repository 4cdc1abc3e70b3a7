// The shape of one rotating phase under an acceleration limit: a trapezoid in rate (ramp up,
// cruise, ramp down), or a triangle when the phase is too short to reach its rate. The same
// arithmetic as rig/sim's ScriptedProfile, so planned times and simulated times agree (the
// sequences tests compare them).
#pragma once

#include "sequences/sequence.hpp"

namespace imurig::seq {

struct RotationShape {
  double peak_rate = 0.0;  // rate reached, unsigned
  double ramp_s = 0.0;     // each of the two ramps
  double cruise_s = 0.0;
  double angle = 0.0;  // unsigned angle turned

  double duration_s() const { return 2.0 * ramp_s + cruise_s; }
  /// False when the phase ends before reaching its commanded rate (a triangle).
  bool reaches(double rate) const { return peak_rate >= rate; }
};

/// Turn exactly `angle` at cruise `rate` with ramps at `accel`: both ramps together turn
/// rate²/accel, the cruise covers the rest. Unsigned, consistent units, rate and accel > 0.
RotationShape shape_for_angle(double rate, double angle, double accel);

/// Rotate for `duration_s` in total, ramps included.
RotationShape shape_for_duration(double rate, double duration_s, double accel);

/// The shape of a rotating phase in SI (rad, rad/s), from the file's degrees.
/// Precondition: p.is_rotation(), finite non-zero rate, accel_dps2 > 0.
RotationShape rotation_shape_si(const Phase& p, double accel_dps2);

}  // namespace imurig::seq
