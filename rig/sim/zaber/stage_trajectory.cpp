#include "rig/sim/zaber/stage_trajectory.hpp"

#include <algorithm>
#include <cmath>
#include <limits>

namespace imurig::sim::zaber {
namespace {

constexpr double kInf = std::numeric_limits<double>::infinity();

double sign_of(double x) {
  return x > 0.0 ? 1.0 : (x < 0.0 ? -1.0 : 0.0);
}

Kinematics eval(const MotionSegment& s, double t) {
  const double tau = t - s.t0;
  if (std::isinf(s.t1) || tau <= s.t1 - t) {
    return {s.p0 + s.v0 * tau + 0.5 * s.a * tau * tau, s.v0 + s.a * tau, s.a};
  }
  // Expansion about the end point: p(t) = p1 − v1 σ + ½ a σ².
  const double sigma = s.t1 - t;
  return {s.p1 - s.v1 * sigma + 0.5 * s.a * sigma * sigma, s.v1 - s.a * sigma, s.a};
}

}  // namespace

Kinematics StageTrajectory::at(double t) const {
  const auto it = std::upper_bound(segments_.begin(), segments_.end(), t,
                                   [](double x, const MotionSegment& s) { return x < s.t0; });
  if (it == segments_.begin()) return {initial_, 0.0, 0.0};
  const MotionSegment& s = *(it - 1);
  if (t >= s.t1) return {s.p1, 0.0, 0.0};
  return eval(s, t);
}

bool StageTrajectory::moving_at(double t) const {
  if (segments_.empty()) return false;
  return t < segments_.back().t1 && t >= segments_.front().t0;
}

std::optional<double> StageTrajectory::planned_end() const {
  if (segments_.empty()) return std::nullopt;
  return segments_.back().t1;
}

Kinematics StageTrajectory::cut(double t) {
  const Kinematics k = at(t);
  // Drop every segment that starts at or after t, then end the one running at t.
  while (!segments_.empty() && segments_.back().t0 >= t) segments_.pop_back();
  if (!segments_.empty() && segments_.back().t1 > t) {
    MotionSegment& s = segments_.back();
    s.t1 = t;
    s.p1 = k.p;
    s.v1 = k.v;
  }
  // At rest after the cut, the table stands where the last segment ended.
  if (segments_.empty()) initial_ = k.p;
  return k;
}

void StageTrajectory::append(double t0, double t1, double p0, double v0, double p1, double v1,
                             double a) {
  if (!(t1 > t0)) return;
  segments_.push_back(MotionSegment{t0, t1, p0, v0, p1, v1, a});
}

void StageTrajectory::move_to(double t, double target, double vmax, double accel) {
  Kinematics k = cut(t);
  double tt = t;
  double p = k.p;
  double v = k.v;
  double d = target - p;
  // Moving away from the target, or too fast to stop before it: come to rest first.
  if (v != 0.0 && (sign_of(v) != sign_of(d) || v * v / (2.0 * accel) > std::abs(d))) {
    const double ramp = std::abs(v) / accel;
    const double p_stop = p + 0.5 * v * ramp;
    append(tt, tt + ramp, p, v, p_stop, 0.0, -sign_of(v) * accel);
    tt += ramp;
    p = p_stop;
    v = 0.0;
    d = target - p;
  }
  if (d == 0.0) return;
  const double s = sign_of(d);
  const double len = std::abs(d);
  const double u = std::abs(v);
  double peak;
  double p_b;  // end of the first ramp
  if (u > vmax) {
    peak = vmax;
    p_b = p + s * (u * u - vmax * vmax) / (2.0 * accel);
    append(tt, tt + (u - vmax) / accel, p, s * u, p_b, s * peak, -s * accel);
    tt += (u - vmax) / accel;
  } else {
    peak = std::min(vmax, std::sqrt(accel * len + 0.5 * u * u));
    p_b = p + s * (peak * peak - u * u) / (2.0 * accel);
    append(tt, tt + (peak - u) / accel, p, s * u, p_b, s * peak, s * accel);
    tt += (peak - u) / accel;
  }
  const double p_c = target - s * peak * peak / (2.0 * accel);  // start of the last ramp
  const double cruise = std::max(0.0, s * (p_c - p_b) / peak);
  if (cruise > 0.0) {
    append(tt, tt + cruise, p_b, s * peak, p_c, s * peak, 0.0);
    tt += cruise;
  }
  append(tt, tt + peak / accel, cruise > 0.0 ? p_c : p_b, s * peak, target, 0.0, -s * accel);
}

void StageTrajectory::run_at(double t, double velocity, double accel) {
  if (velocity == 0.0) {
    stop(t, accel);
    return;
  }
  const Kinematics k = cut(t);
  double tt = t;
  double p = k.p;
  if (k.v != velocity) {
    const double ramp = std::abs(velocity - k.v) / accel;
    const double p_end = p + 0.5 * (k.v + velocity) * ramp;
    append(tt, tt + ramp, p, k.v, p_end, velocity, sign_of(velocity - k.v) * accel);
    tt += ramp;
    p = p_end;
  }
  segments_.push_back(MotionSegment{tt, kInf, p, velocity, p, velocity, 0.0});
}

void StageTrajectory::stop(double t, double accel) {
  const Kinematics k = cut(t);
  if (k.v == 0.0) return;
  const double natural = k.v * std::abs(k.v) / (2.0 * accel);
  const double end = std::round(k.p + natural);
  const double d = end - k.p;
  if (d * k.v <= 0.0) return;  // less than half a microstep to go: stopped by the cut
  const double ramp = 2.0 * d / k.v;
  append(t, t + ramp, k.p, k.v, end, 0.0, -k.v / ramp);
}

void StageTrajectory::halt(double t) {
  cut(t);
}

void StageTrajectory::clear(double position) {
  segments_.clear();
  initial_ = position;
}

std::optional<double> StageTrajectory::first_crossing(double t_from, double position) const {
  for (const MotionSegment& s : segments_) {
    if (s.t1 <= t_from) continue;
    const double lo = std::max(s.t0, t_from);
    const double hi = s.t1;
    const double c = s.p0 - position;
    double roots[2];
    int n = 0;
    if (s.a == 0.0) {
      if (s.v0 != 0.0) roots[n++] = -c / s.v0;
    } else {
      const double disc = s.v0 * s.v0 - 2.0 * s.a * c;
      if (disc >= 0.0) {
        const double r = std::sqrt(disc);
        roots[n++] = (-s.v0 - r) / s.a;
        roots[n++] = (-s.v0 + r) / s.a;
      }
    }
    std::optional<double> best;
    for (int i = 0; i < n; ++i) {
      const double tc = s.t0 + roots[i];
      if (tc >= lo && tc <= hi && (!best || tc < *best)) best = tc;
    }
    if (best) return best;
  }
  return std::nullopt;
}

double StageTrajectory::motion_start() const {
  return segments_.empty() ? 0.0 : segments_.front().t0;
}

double StageTrajectory::motion_end() const {
  return segments_.empty() ? 0.0 : segments_.back().t1;
}

}  // namespace imurig::sim::zaber
