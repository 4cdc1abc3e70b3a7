#include "rig/analysis/table_motion_model.hpp"

#include <algorithm>
#include <cmath>

namespace imurig::analysis {

namespace {

// Rate ramps up at a for t_up, holds for t_cruise, ramps down at a for t_down (= the peak / a):
// kinematics τ after the start, relative to the start angle. sign is the direction.
TableKinematics trapezoid(double tau, double a, double peak, double t_up, double t_cruise,
                          double sign) {
  TableKinematics k;
  const double t_down = peak / a;
  if (tau <= 0.0) return k;
  if (tau < t_up) {
    k.angle_deg = 0.5 * a * tau * tau;
    k.rate_dps = a * tau;
    k.accel_dps2 = a;
  } else if (tau < t_up + t_cruise) {
    k.angle_deg = 0.5 * a * t_up * t_up + peak * (tau - t_up);
    k.rate_dps = peak;
  } else {
    const double d = std::min(tau - t_up - t_cruise, t_down);
    k.angle_deg = 0.5 * a * t_up * t_up + peak * t_cruise + peak * d - 0.5 * a * d * d;
    k.rate_dps = peak - a * d;
    k.accel_dps2 = d < t_down ? -a : 0.0;
  }
  k.angle_deg *= sign;
  k.rate_dps *= sign;
  k.accel_dps2 *= sign;
  return k;
}

struct Shape {
  double peak, t_up, t_cruise;
};

Shape shape_of(const TableMove& m) {
  const double a = m.accel_dps2;
  const double v = std::abs(m.rate_dps);
  if (m.kind == TableMove::Kind::kRelative) {
    const double d = std::abs(m.distance_deg);
    if (d >= v * v / a) return {v, v / a, (d - v * v / a) / v};
    const double peak = std::sqrt(d * a);  // a triangle: too short to reach the rate
    return {peak, peak / a, 0.0};
  }
  const double run = std::max(0.0, m.t_stop_s - m.t0_s);
  if (run >= v / a) return {v, v / a, run - v / a};
  return {a * run, run, 0.0};  // stopped while still ramping up
}

}  // namespace

TableKinematics TableMove::at(double t_s) const {
  const Shape s = shape_of(*this);
  const double sign =
      kind == Kind::kRelative ? (distance_deg < 0 ? -1.0 : 1.0) : (rate_dps < 0 ? -1.0 : 1.0);
  TableKinematics k = trapezoid(t_s - t0_s, accel_dps2, s.peak, s.t_up, s.t_cruise, sign);
  k.angle_deg += start_deg;
  return k;
}

double TableMove::end_s() const {
  const Shape s = shape_of(*this);
  return t0_s + s.t_up + s.t_cruise + s.peak / accel_dps2;
}

TableMotionModel::TableMotionModel(double initial_deg, std::vector<TableMove> moves)
    : initial_deg_(initial_deg), moves_(std::move(moves)) {
  std::sort(moves_.begin(), moves_.end(),
            [](const TableMove& a, const TableMove& b) { return a.t0_s < b.t0_s; });
}

TableKinematics TableMotionModel::at(double t_s) const {
  // The last move that has started rules (each ends before the next starts).
  const auto it = std::upper_bound(moves_.begin(), moves_.end(), t_s,
                                   [](double t, const TableMove& m) { return t < m.t0_s; });
  if (it == moves_.begin()) return {initial_deg_, 0.0, 0.0};
  return std::prev(it)->at(t_s);
}

bool TableMotionModel::moving_near(double t_s, double margin_s) const {
  return std::any_of(moves_.begin(), moves_.end(), [&](const TableMove& m) {
    return t_s >= m.t0_s - margin_s && t_s <= m.end_s() + margin_s;
  });
}

}  // namespace imurig::analysis
