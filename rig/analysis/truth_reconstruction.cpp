#include "rig/analysis/truth_reconstruction.hpp"

#include <Eigen/Dense>
#include <algorithm>
#include <cmath>
#include <stdexcept>

#include "estimators/quaternion.hpp"

namespace imurig::analysis {

namespace {

using rig::RigClock;

double host_us(RigClock::time_point t) {
  return std::chrono::duration<double, std::micro>(t.time_since_epoch()).count();
}

// Host clock → module seconds, through the fitted offset and rate (module µs = offset + rate·host
// µs).
struct ClockMap {
  rig::module::ClockFit fit;
  double module_s(RigClock::time_point t) const {
    return (fit.offset_us + fit.rate * host_us(t)) * 1e-6;
  }
  double module_s(RigClock::duration d) const {
    return fit.rate * std::chrono::duration<double>(d).count();
  }
};

// A read-back on the module clock.
struct Observation {
  double t_s = 0.0;
  double deg = 0.0;
  double uncertainty_s = 0.0;  // the device sampled within ± this of t_s
  bool busy = false;
  RigClock::time_point t_host{};
};

// Least squares over a move's timing parameters (t0, and t_stop for a velocity move) by
// Gauss–Newton with a numeric Jacobian: the profile is piecewise quadratic in time, so a few
// iterations converge from the host's command timestamps, which are within milliseconds.
class MoveFit {
 public:
  MoveFit(TableMove& move, const std::vector<Observation>& obs) : move_(move), obs_(obs) {}

  double run() {
    used_.assign(obs_.size(), true);
    iterate();
    // One robust pass: a read-back far off the profile (a reply stamped late by a stalled host)
    // must not drag the fit; the deviation check still sees it.
    const double rms = residual_rms();
    const double cut = std::max(5.0 * rms, 0.02);
    for (std::size_t k = 0; k < obs_.size(); ++k) used_[k] = std::abs(residual(k)) <= cut;
    iterate();
    return residual_rms();
  }

 private:
  int parameters() const {
    return move_.kind == TableMove::Kind::kVelocity && std::isfinite(move_.t_stop_s) ? 2 : 1;
  }
  double& parameter(int i) { return i == 0 ? move_.t0_s : move_.t_stop_s; }
  double residual(std::size_t k) const { return obs_[k].deg - move_.at(obs_[k].t_s).angle_deg; }

  double residual_rms() const {
    double ss = 0.0;
    std::size_t n = 0;
    for (std::size_t k = 0; k < obs_.size(); ++k) {
      if (!used_[k]) continue;
      ss += residual(k) * residual(k);
      ++n;
    }
    return n > 0 ? std::sqrt(ss / static_cast<double>(n)) : 0.0;
  }

  void iterate() {
    const int p = parameters();
    constexpr double kStep = 1e-5;  // s
    for (int it = 0; it < 12; ++it) {
      Eigen::Matrix2d jtj = Eigen::Matrix2d::Zero();
      Eigen::Vector2d jtr = Eigen::Vector2d::Zero();
      for (std::size_t k = 0; k < obs_.size(); ++k) {
        if (!used_[k]) continue;
        const double r = residual(k);
        Eigen::Vector2d j = Eigen::Vector2d::Zero();
        for (int i = 0; i < p; ++i) {
          double& x = parameter(i);
          const double saved = x;
          x = saved + kStep;
          const double r_plus = residual(k);
          x = saved;
          j(i) = (r_plus - r) / kStep;
        }
        jtj += j * j.transpose();
        jtr += j * r;
      }
      if (p == 1) {
        if (jtj(0, 0) <= 0.0) return;
        const double step = -jtr(0) / jtj(0, 0);
        parameter(0) += std::clamp(step, -0.5, 0.5);
        if (std::abs(step) < 1e-9) return;
      } else {
        const Eigen::Vector2d step = -jtj.ldlt().solve(jtr);
        if (!step.allFinite()) return;
        parameter(0) += std::clamp(step(0), -0.5, 0.5);
        parameter(1) += std::clamp(step(1), -0.5, 0.5);
        if (step.cwiseAbs().maxCoeff() < 1e-9) return;
      }
    }
  }

  TableMove& move_;
  const std::vector<Observation>& obs_;
  std::vector<bool> used_;
};

Quat yaw_rotation(double angle_rad) {
  return Quat(std::cos(0.5 * angle_rad), 0.0, 0.0, std::sin(0.5 * angle_rad));
}

// TRIAD: the primary pair (table axis ↔ world down) exact, the field fixes the heading.
Quat triad(const Vec3& axis_b, const Vec3& field_b, const Vec3& field_w) {
  const Vec3 down = Vec3::UnitZ();
  const Vec3 t1 = axis_b.normalized();
  const Vec3 t2 = t1.cross(field_b).normalized();
  const Vec3 s1 = down;
  const Vec3 s2 = s1.cross(field_w).normalized();
  Mat3 body, world;
  body << t1, t2, t1.cross(t2);
  world << s1, s2, s1.cross(s2);
  return Quat(Mat3(world * body.transpose())).normalized();
}

// One time shift per ramp of the table (where the profile accelerates), fitted by Gauss–Newton
// from the run's global shift: y = scale · rate(t + ε) over the ramp and 0.1 s either side.
std::vector<RampShift> fit_ramp_shifts(const ImuRecording& imu, const TableMotionModel& model,
                                       const Vec3& axis_b, const Vec3& bias, double clock_rate,
                                       double scale, double global_shift) {
  std::vector<RampShift> out;
  const std::size_t n = imu.gyr.size();
  std::size_t i = 0;
  while (i < n) {
    if (model.at(ns_to_s(imu.gyr[i].t_ns) + global_shift).accel_dps2 == 0.0) {
      ++i;
      continue;
    }
    std::size_t end = i;
    while (end < n && model.at(ns_to_s(imu.gyr[end].t_ns) + global_shift).accel_dps2 != 0.0) ++end;
    const std::size_t lo = i >= 10 ? i - 10 : 0;
    const std::size_t hi = std::min(n, end + 10);
    double eps = global_shift, leverage = 0.0;
    for (int it = 0; it < 8; ++it) {
      double jtj = 0.0, jtr = 0.0;
      for (std::size_t k = lo; k < hi; ++k) {
        const TriadSample& s = imu.gyr[k];
        const TableKinematics m = model.at(ns_to_s(s.t_ns) + eps);
        const double y = axis_b.dot(s.v - bias) * kRadToDeg / clock_rate;
        const double j = -scale * m.accel_dps2;
        jtj += j * j;
        jtr += j * (y - scale * m.rate_dps);
      }
      leverage = jtj;
      if (jtj <= 0.0) break;
      const double step = std::clamp(-jtr / jtj, -0.002, 0.002);
      eps += step;
      if (std::abs(step) < 1e-8) break;
    }
    // A ramp too short to say anything, or one that disagrees wildly (a stall), keeps the run's.
    if (leverage > 0.0 && std::abs(eps - global_shift) < 0.005) {
      const double t_mid = 0.5 * (ns_to_s(imu.gyr[i].t_ns) + ns_to_s(imu.gyr[end - 1].t_ns));
      out.push_back({t_mid, eps});
    }
    i = end;
  }
  return out;
}

}  // namespace

double ReconstructedTruth::shift_at(double t_s) const {
  if (ramp_shifts.empty()) return gyro_time_shift_s;
  if (t_s <= ramp_shifts.front().t_s) return ramp_shifts.front().shift_s;
  if (t_s >= ramp_shifts.back().t_s) return ramp_shifts.back().shift_s;
  const auto hi = std::upper_bound(ramp_shifts.begin(), ramp_shifts.end(), t_s,
                                   [](double t, const RampShift& r) { return t < r.t_s; });
  const auto lo = std::prev(hi);
  const double w = (t_s - lo->t_s) / (hi->t_s - lo->t_s);
  return lo->shift_s + w * (hi->shift_s - lo->shift_s);
}

nlohmann::json ReconstructedTruth::summary() const {
  nlohmann::json moves = nlohmann::json::array();
  for (const TableMove& m : table.moves()) {
    nlohmann::json j{{"kind", m.kind == TableMove::Kind::kRelative ? "relative" : "velocity"},
                     {"t0_s", m.t0_s},
                     {"accel_dps2", m.accel_dps2},
                     {"rate_dps", m.rate_dps},
                     {"start_deg", m.start_deg}};
    if (m.kind == TableMove::Kind::kRelative) j["distance_deg"] = m.distance_deg;
    if (std::isfinite(m.t_stop_s)) j["t_stop_s"] = m.t_stop_s;
    moves.push_back(j);
  }
  nlohmann::json ramps = nlohmann::json::array();
  for (const RampShift& r : ramp_shifts) ramps.push_back({r.t_s, r.shift_s});
  return {
      {"clock",
       {{"offset_us", clock.offset_us},
        {"rate", clock.rate},
        {"ppm", (clock.rate - 1.0) * 1e6},
        {"min_round_trip_us", clock.min_round_trip_us},
        {"residual_rms_us", clock.residual_rms_us},
        {"exchanges_used", clock.exchanges_used}}},
      {"initial_deg", table.initial_deg()},
      {"moves", moves},
      {"gyro_time_shift_s", gyro_time_shift_s},
      {"ramp_shifts", ramps},
      {"gyro_axis_scale", gyro_axis_scale},
      {"axis_b", {axis_b.x(), axis_b.y(), axis_b.z()}},
      {"axis_vs_gravity_deg", axis_vs_gravity_deg},
      {"gyro_bias_rest_rad_s",
       {gyro_bias_rest_rad_s.x(), gyro_bias_rest_rad_s.y(), gyro_bias_rest_rad_s.z()}},
      {"q_rest_wxyz", {q_rest.w(), q_rest.x(), q_rest.y(), q_rest.z()}},
      {"b0_world_uT", {b0_world_uT.x(), b0_world_uT.y(), b0_world_uT.z()}},
      {"b0_estimated", b0_estimated},
      {"readbacks_used", readbacks_used},
      {"readback_residual_rms_deg", readback_residual_rms_deg},
      {"max_deviation_deg", max_deviation_deg},
      {"rest_samples", rest_samples},
  };
}

ReconstructedTruth reconstruct_truth(const campaign::RunCapture& capture, const ImuRecording& imu,
                                     const TruthOptions& options) {
  if (imu.gyr.empty()) throw std::invalid_argument("truth: the recording has no gyro samples");
  if (capture.readbacks.empty()) {
    throw std::invalid_argument("truth: the run logged no position read-back of the table");
  }
  if (capture.clock.exchanges_used == 0) {
    throw std::invalid_argument("truth: no time-sync exchange maps the host clock to the module's");
  }
  ReconstructedTruth truth;
  truth.clock = capture.clock;
  const ClockMap clock{capture.clock};

  // ---- 1. read-backs on the module clock ----
  std::vector<Observation> obs;
  obs.reserve(capture.readbacks.size());
  for (const rig::PositionReading& r : capture.readbacks) {
    obs.push_back(
        {clock.module_s(r.t_host), r.degrees, clock.module_s(r.uncertainty), r.busy, r.t_host});
  }

  // ---- 2. moves from the commanded motions, timing fitted to the read-backs ----
  std::vector<TableMove> moves;
  std::vector<std::pair<RigClock::time_point, RigClock::time_point>> windows;  // host
  for (std::size_t i = 0; i < capture.phases.size(); ++i) {
    const campaign::PhaseRecord& phase = capture.phases[i];
    const rig::CommandedMotion& m = phase.motion;
    if (m.kind != rig::CommandedMotion::Kind::kRelative &&
        m.kind != rig::CommandedMotion::Kind::kVelocity) {
      continue;
    }
    TableMove move;
    move.kind = m.kind == rig::CommandedMotion::Kind::kRelative ? TableMove::Kind::kRelative
                                                                : TableMove::Kind::kVelocity;
    move.t0_s = clock.module_s(m.t_start);
    // The stage runs on real (host) seconds, the model on module seconds: a crystal 50 ppm fast
    // sees the table turn 50 ppm slower (4° of drift in 300 s at 270 °/s if ignored).
    const double k = capture.clock.rate;
    move.accel_dps2 = (m.accel_dps2 > 0 ? m.accel_dps2 : capture.accel_dps2) / (k * k);
    if (!(move.accel_dps2 > 0)) {
      throw std::invalid_argument("truth: phase " + std::to_string(phase.index + 1) +
                                  " has no known acceleration");
    }
    move.rate_dps = m.rate_dps / k;
    move.distance_deg = m.distance_degrees;
    move.start_deg = m.start_degrees;
    // The exact start: the last read-back at rest before the command (integer microsteps).
    for (const Observation& o : obs) {
      if (o.t_host > m.t_start) break;
      if (!o.busy) move.start_deg = o.deg;
    }
    if (move.kind == TableMove::Kind::kVelocity &&
        phase.stop.kind == rig::CommandedMotion::Kind::kStop) {
      move.t_stop_s = clock.module_s(phase.stop.t_start);
    }
    moves.push_back(move);
    const auto next_begin =
        i + 1 < capture.phases.size() ? capture.phases[i + 1].t_begin : RigClock::time_point::max();
    windows.emplace_back(phase.t_begin, next_begin);
  }
  double ss = 0.0;
  std::size_t used = 0;
  for (std::size_t j = 0; j < moves.size(); ++j) {
    std::vector<Observation> window;
    for (const Observation& o : obs) {
      if (o.t_host >= windows[j].first && o.t_host < windows[j].second) window.push_back(o);
    }
    if (window.empty()) continue;
    const double rms = MoveFit(moves[j], window).run();
    ss += rms * rms * static_cast<double>(window.size());
    used += window.size();
  }
  // The angle before any motion: the first read-back (at rest, exact).
  truth.table = TableMotionModel(obs.front().deg, std::move(moves));
  truth.readbacks_used = used;
  truth.readback_residual_rms_deg = used > 0 ? std::sqrt(ss / static_cast<double>(used)) : 0.0;

  // ---- 5. departure from the profile beyond the timing uncertainty ----
  for (const Observation& o : obs) {
    const TableKinematics k = truth.table.at(o.t_s);
    const double explained = std::abs(k.rate_dps) * o.uncertainty_s;
    truth.max_deviation_deg =
        std::max(truth.max_deviation_deg, std::abs(o.deg - k.angle_deg) - explained);
  }

  // ---- 3./4. rest phase, axis, gyro refinement ----
  const TableMotionModel& model = truth.table;
  const bool has_motion = !model.moves().empty();
  const double first_move_s = has_motion ? model.moves().front().t0_s : 0.0;
  auto at_rest = [&](double t) { return !model.moving_near(t, options.rest_margin_s); };
  auto in_initial_rest = [&](double t) {
    return at_rest(t) && (!has_motion || t < first_move_s - options.rest_margin_s);
  };

  Vec3 bias = Vec3::Zero();
  std::size_t n_bias = 0;
  for (const TriadSample& s : imu.gyr) {
    if (!at_rest(ns_to_s(s.t_ns))) continue;
    bias += s.v;
    ++n_bias;
  }
  if (n_bias > 0) bias /= static_cast<double>(n_bias);
  truth.gyro_bias_rest_rad_s = bias;

  // The initial rest (or, if the record starts moving, every rest) for gravity, field and the
  // reference angle.
  bool initial = true;
  auto rest_window = [&](double t) { return initial ? in_initial_rest(t) : at_rest(t); };
  Vec3 acc_mean = Vec3::Zero(), mag_mean = Vec3::Zero();  // mag: at the reference angle
  double t_rest_sum = 0.0;
  std::size_t n_acc = 0, n_mag = 0;
  for (int pass = 0; pass < 2 && n_acc == 0; ++pass) {
    initial = pass == 0;
    for (const TriadSample& s : imu.acc) {
      if (!rest_window(ns_to_s(s.t_ns))) continue;
      acc_mean += s.v;
      t_rest_sum += ns_to_s(s.t_ns);
      ++n_acc;
    }
  }
  truth.rest_samples = n_acc;
  if (n_acc == 0) {
    truth.flags.emplace_back("no_rest_phase");
    acc_mean = Vec3(0, 0, kGravity);
  } else {
    acc_mean /= static_cast<double>(n_acc);
  }
  const Vec3 up_b = acc_mean.normalized();  // at rest f_B = −Rᵀ g_W: the world's up
  const double theta_ref_deg =
      n_acc > 0 ? model.at(t_rest_sum / static_cast<double>(n_acc)).angle_deg : model.initial_deg();

  // The table axis in the sensor frame: the least-squares direction of the bias-corrected gyro
  // against the profile's rate (a positive table rate turns the sensor about +axis_b).
  Vec3 axis = Vec3::Zero();
  for (const TriadSample& s : imu.gyr) {
    const TableKinematics k = model.at(ns_to_s(s.t_ns));
    if (k.accel_dps2 != 0.0 || k.rate_dps == 0.0) continue;  // cruise only: no timing leverage
    axis += k.rate_dps * (s.v - bias);
  }
  truth.axis_b = axis.norm() > 0 ? Vec3(axis.normalized()) : Vec3(-up_b);
  truth.axis_vs_gravity_deg = std::acos(std::clamp(truth.axis_b.dot(-up_b), -1.0, 1.0)) * kRadToDeg;

  // Gyro refinement: y = k · rate(t + ε) over the motion, Gauss–Newton in (k, ε).
  if (options.refine_with_gyro && has_motion) {
    double scale = 1.0, shift = 0.0;
    for (int it = 0; it < 10; ++it) {
      Eigen::Matrix2d jtj = Eigen::Matrix2d::Zero();
      Eigen::Vector2d jtr = Eigen::Vector2d::Zero();
      for (const TriadSample& s : imu.gyr) {
        const double t = ns_to_s(s.t_ns);
        if (!model.moving_near(t, 0.2)) continue;
        const TableKinematics k = model.at(t + shift);
        // The gyro measures per real second; the model is per module second.
        const double y = truth.axis_b.dot(s.v - bias) * kRadToDeg / capture.clock.rate;
        const double r = y - scale * k.rate_dps;
        const Eigen::Vector2d j(-k.rate_dps, -scale * k.accel_dps2);
        jtj += j * j.transpose();
        jtr += j * r;
      }
      const Eigen::Vector2d step = -jtj.ldlt().solve(jtr);
      if (!step.allFinite()) break;
      scale += step(0);
      shift += std::clamp(step(1), -0.01, 0.01);
      if (std::abs(step(1)) < 1e-8 && std::abs(step(0)) < 1e-9) break;
    }
    truth.gyro_axis_scale = scale;
    if (std::abs(shift) <= options.max_gyro_shift_s && std::isfinite(shift)) {
      truth.gyro_time_shift_s = shift;
      // Then each ramp on its own: a residual clock-rate error (host jitter limits the sync fit
      // to about a ppm) makes the shift drift across a long cruise, and the ramps at both ends
      // of every move measure it.
      truth.ramp_shifts =
          fit_ramp_shifts(imu, model, truth.axis_b, bias, capture.clock.rate, scale, shift);
    } else {
      truth.flags.emplace_back("gyro_timing_mismatch");
    }
  }

  // The field at rest, from every rest phase: a sample taken after the table turned by Δθ is
  // turned back about the axis, so the rests after the motion sharpen the heading too (0.3 µT of
  // noise on a 9.4 µT horizontal field is 0.05° over 30 s of one rest).
  for (const TriadSample& s : imu.mag) {
    const double t = ns_to_s(s.t_ns);
    if (!at_rest(t)) continue;
    const double turned = (model.at(t).angle_deg - theta_ref_deg) * kDegToRad;
    mag_mean += Eigen::AngleAxisd(turned, truth.axis_b) *
                (options.mag_correction * (s.v - options.mag_hard_iron_uT));
    ++n_mag;
  }
  if (n_mag > 0) mag_mean /= static_cast<double>(n_mag);

  // Heading reference.
  if (options.b0_world_uT) {
    truth.b0_world_uT = *options.b0_world_uT;
  } else {
    // Magnetic north in NED: the field's vertical part along the axis (down), the rest north.
    const double vertical = mag_mean.dot(truth.axis_b);
    truth.b0_world_uT = Vec3((mag_mean - vertical * truth.axis_b).norm(), 0.0, vertical);
    truth.b0_estimated = true;
  }
  if (n_mag == 0 || (mag_mean - mag_mean.dot(truth.axis_b) * truth.axis_b).norm() == 0.0) {
    truth.flags.emplace_back("no_heading_reference");
    truth.q_rest = Quat::FromTwoVectors(truth.axis_b, Vec3::UnitZ());
  } else {
    truth.q_rest = triad(truth.axis_b, mag_mean, truth.b0_world_uT);
  }

  // ---- the series, one sample per gyro sample ----
  truth.series.reserve(imu.gyr.size());
  for (const TriadSample& s : imu.gyr) {
    const double t_s = ns_to_s(s.t_ns);
    const TableKinematics k = model.at(t_s + truth.shift_at(t_s));
    est::TruthSample t;
    t.t_ns = s.t_ns;
    t.q_wb = (yaw_rotation((k.angle_deg - theta_ref_deg) * kDegToRad) * truth.q_rest).normalized();
    t.table_rate_rad_s = std::abs(k.rate_dps) * capture.clock.rate * kDegToRad;  // per real s
    truth.series.push_back(t);
  }

  if (truth.max_deviation_deg > options.deviation_threshold_deg) {
    truth.flags.emplace_back("readback_deviation");
  }
  if (capture.fault) truth.flags.emplace_back("run_fault");
  return truth;
}

}  // namespace imurig::analysis
