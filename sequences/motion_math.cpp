#include "sequences/motion_math.hpp"

#include <cmath>

namespace imurig::seq {

RotationShape shape_for_angle(double rate, double angle, double accel) {
  RotationShape s;
  s.angle = angle;
  if (angle >= rate * rate / accel) {
    s.peak_rate = rate;
    s.ramp_s = rate / accel;
    s.cruise_s = (angle - rate * s.ramp_s) / rate;
  } else {
    s.peak_rate = std::sqrt(angle * accel);  // triangle: angle = peak²/accel
    s.ramp_s = s.peak_rate / accel;
    s.cruise_s = 0.0;
  }
  return s;
}

RotationShape shape_for_duration(double rate, double duration_s, double accel) {
  RotationShape s;
  if (duration_s >= 2.0 * rate / accel) {
    s.peak_rate = rate;
    s.ramp_s = rate / accel;
    s.cruise_s = duration_s - 2.0 * s.ramp_s;
  } else {
    s.ramp_s = 0.5 * duration_s;
    s.peak_rate = accel * s.ramp_s;
    s.cruise_s = 0.0;
  }
  s.angle = s.peak_rate * (s.ramp_s + s.cruise_s);
  return s;
}

RotationShape rotation_shape_si(const Phase& p, double accel_dps2) {
  const double rate = std::abs(p.rate_dps * kDegToRad);
  const double accel = accel_dps2 * kDegToRad;
  if (p.kind == Phase::Kind::kRotateRevolutions) {
    return shape_for_angle(rate, p.revolutions * 2.0 * kPi, accel);
  }
  return shape_for_duration(rate, p.duration_s, accel);
}

}  // namespace imurig::seq
