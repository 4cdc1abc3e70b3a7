#include "rig/sim/table_profile.hpp"

#include <algorithm>
#include <cmath>
#include <stdexcept>
#include <string>

namespace imurig::sim {
namespace {

constexpr double kTwoPi = 2.0 * kPi;

// Shape of one rotating phase: peak rate reached, ramp time (each side), cruise time and the
// unsigned angle turned.
struct RotationShape {
  double peak_rate;
  double ramp_s;
  double cruise_s;
  double angle;
};

RotationShape rotation_shape(const ProfilePhase& p, double accel) {
  const double rate = std::abs(p.rate_rad_s);
  RotationShape s{};
  if (p.kind == ProfilePhase::Kind::kRevolutions) {
    s.angle = p.revolutions * kTwoPi;
    // Both ramps together turn rate²/a; the cruise covers the rest exactly.
    if (s.angle >= rate * rate / accel) {
      s.peak_rate = rate;
      s.ramp_s = rate / accel;
      s.cruise_s = (s.angle - rate * s.ramp_s) / rate;
    } else {
      s.peak_rate = std::sqrt(s.angle * accel);  // triangle: angle = peak²/a
      s.ramp_s = s.peak_rate / accel;
      s.cruise_s = 0.0;
    }
  } else {  // kDuration: the duration includes both ramps
    if (p.duration_s >= 2.0 * rate / accel) {
      s.peak_rate = rate;
      s.ramp_s = rate / accel;
      s.cruise_s = p.duration_s - 2.0 * s.ramp_s;
    } else {
      s.ramp_s = 0.5 * p.duration_s;
      s.peak_rate = accel * s.ramp_s;
      s.cruise_s = 0.0;
    }
    s.angle = s.peak_rate * (s.ramp_s + s.cruise_s);
  }
  return s;
}

void validate_phase(const ProfilePhase& p, std::size_t i) {
  const std::string where = "ScriptedProfile: phase " + std::to_string(i) + ": ";
  switch (p.kind) {
    case ProfilePhase::Kind::kRest:
      if (!std::isfinite(p.duration_s) || p.duration_s < 0.0)
        throw std::invalid_argument(where + "rest duration_s must be finite and >= 0");
      return;
    case ProfilePhase::Kind::kRevolutions:
      if (!std::isfinite(p.rate_rad_s) || p.rate_rad_s == 0.0)
        throw std::invalid_argument(where + "rate_rad_s must be finite and non-zero");
      if (!std::isfinite(p.revolutions) || p.revolutions <= 0.0)
        throw std::invalid_argument(where +
                                    "revolutions must be finite and > 0 (direction "
                                    "comes from the sign of rate_rad_s)");
      return;
    case ProfilePhase::Kind::kDuration:
      if (!std::isfinite(p.rate_rad_s) || p.rate_rad_s == 0.0)
        throw std::invalid_argument(where + "rate_rad_s must be finite and non-zero");
      if (!std::isfinite(p.duration_s) || p.duration_s <= 0.0)
        throw std::invalid_argument(where + "duration_s must be finite and > 0");
      return;
  }
  throw std::invalid_argument(where + "unknown phase kind");
}

}  // namespace

ProfilePhase ProfilePhase::rest(double duration_s) {
  ProfilePhase p;
  p.kind = Kind::kRest;
  p.duration_s = duration_s;
  return p;
}

ProfilePhase ProfilePhase::revolutions_at(double rate_rad_s, double revolutions) {
  ProfilePhase p;
  p.kind = Kind::kRevolutions;
  p.rate_rad_s = rate_rad_s;
  p.revolutions = revolutions;
  return p;
}

ProfilePhase ProfilePhase::rotate_for(double rate_rad_s, double duration_s) {
  ProfilePhase p;
  p.kind = Kind::kDuration;
  p.rate_rad_s = rate_rad_s;
  p.duration_s = duration_s;
  return p;
}

double ScriptedProfile::phase_duration_s(const ProfilePhase& phase, double accel_rad_s2) {
  if (phase.kind == ProfilePhase::Kind::kRest) return phase.duration_s;
  const RotationShape s = rotation_shape(phase, accel_rad_s2);
  return 2.0 * s.ramp_s + s.cruise_s;
}

ScriptedProfile::ScriptedProfile(std::vector<ProfilePhase> phases, double accel_limit_rad_s2,
                                 double initial_angle_rad)
    : phases_(std::move(phases)),
      accel_limit_rad_s2_(accel_limit_rad_s2),
      initial_angle_rad_(initial_angle_rad) {
  if (!std::isfinite(accel_limit_rad_s2_) || accel_limit_rad_s2_ <= 0.0)
    throw std::invalid_argument("ScriptedProfile: accel_limit_rad_s2 must be finite and > 0");
  if (!std::isfinite(initial_angle_rad_))
    throw std::invalid_argument("ScriptedProfile: initial_angle_rad must be finite");
  for (std::size_t i = 0; i < phases_.size(); ++i) validate_phase(phases_[i], i);

  segments_.reserve(3 * phases_.size());
  phase_bounds_s_.reserve(phases_.size() + 1);
  phase_end_angle_rad_.reserve(phases_.size());
  double t = 0.0;
  double angle = initial_angle_rad_;
  phase_bounds_s_.push_back(t);
  for (const ProfilePhase& p : phases_) {
    if (p.kind == ProfilePhase::Kind::kRest) {
      t += p.duration_s;
    } else {
      const RotationShape s = rotation_shape(p, accel_limit_rad_s2_);
      const double sign = p.rate_rad_s > 0.0 ? 1.0 : -1.0;
      // A revolutions phase's end angle is set, not integrated: start + N·2π exactly.
      const double angle_end = angle + sign * s.angle;
      append_rotation(t, angle, sign, s.peak_rate, s.ramp_s, s.cruise_s, angle_end);
      t = segments_.back().t1;
      angle = angle_end;
    }
    phase_bounds_s_.push_back(t);
    phase_end_angle_rad_.push_back(angle);
  }
  if (!segments_.empty()) {
    motion_start_s_ = segments_.front().t0;
    motion_end_s_ = segments_.back().t1;
  }
}

void ScriptedProfile::append_rotation(double t_start, double angle_start, double sign,
                                      double peak_rate, double ramp_s, double cruise_s,
                                      double angle_end) {
  const double a = sign * accel_limit_rad_s2_;
  const double w = sign * peak_rate;
  const double ramp_angle = 0.5 * w * ramp_s;  // angle turned by one ramp
  const Segment up{t_start, t_start + ramp_s, angle_start, 0.0, angle_start + ramp_angle, w, a};
  const double down_angle0 = angle_end - ramp_angle;
  segments_.push_back(up);
  double t = up.t1;
  if (cruise_s > 0.0) {
    segments_.push_back(Segment{t, t + cruise_s, up.angle1, w, down_angle0, w, 0.0});
    t += cruise_s;
  }
  const Segment down{t, t + ramp_s, down_angle0, w, angle_end, 0.0, -a};
  segments_.push_back(down);
}

TableState ScriptedProfile::state(double t_s) const {
  // Last moving piece that has started by t_s; between pieces the table rests at the angle
  // where the previous piece ended.
  const auto it = std::upper_bound(segments_.begin(), segments_.end(), t_s,
                                   [](double t, const Segment& s) { return t < s.t0; });
  if (it == segments_.begin()) return TableState{initial_angle_rad_, 0.0, 0.0};
  const Segment& s = *(it - 1);
  if (t_s >= s.t1) return TableState{s.angle1, 0.0, 0.0};
  const double tau = t_s - s.t0;
  const double sigma = s.t1 - t_s;
  TableState out;
  out.accel_rad_s2 = s.accel;
  if (tau <= sigma) {
    out.angle_rad = s.angle0 + s.rate0 * tau + 0.5 * s.accel * tau * tau;
    out.rate_rad_s = s.rate0 + s.accel * tau;
  } else {
    // Taylor expansion about the piece's end: θ(t) = θ1 − ω1 σ + ½ α σ².
    out.angle_rad = s.angle1 - s.rate1 * sigma + 0.5 * s.accel * sigma * sigma;
    out.rate_rad_s = s.rate1 - s.accel * sigma;
  }
  return out;
}

ScriptedProfile paper_scenario_profile(double rate_dps, double revolutions, double rest_before_s,
                                       double record_s, double accel_dps2) {
  const double accel = accel_dps2 * kDegToRad;
  if (!std::isfinite(accel) || accel <= 0.0)
    throw std::invalid_argument("paper_scenario_profile: accel_dps2 must be finite and > 0");
  if (!std::isfinite(rest_before_s) || rest_before_s < 0.0)
    throw std::invalid_argument("paper_scenario_profile: rest_before_s must be finite and >= 0");
  const ProfilePhase turn = ProfilePhase::revolutions_at(rate_dps * kDegToRad, revolutions);
  validate_phase(turn, 1);
  const double motion_s = ScriptedProfile::phase_duration_s(turn, accel);
  const double rest_after = record_s - rest_before_s - motion_s;
  if (!std::isfinite(record_s) || rest_after < 0.0) {
    throw std::invalid_argument("paper_scenario_profile: record_s = " + std::to_string(record_s) +
                                " s is shorter than rest_before_s + motion = " +
                                std::to_string(rest_before_s + motion_s) + " s");
  }
  return ScriptedProfile({ProfilePhase::rest(rest_before_s), turn, ProfilePhase::rest(rest_after)},
                         accel);
}

}  // namespace imurig::sim
