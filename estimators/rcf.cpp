#include "estimators/rcf.hpp"

#include <algorithm>
#include <cmath>
#include <stdexcept>
#include <string>

#include "estimators/plausibility.hpp"

namespace imurig::est {
namespace {

// Bias covariances are kept in (0.01 °/s)² so that their numbers stay near 1 (Laidig & Seel
// 2023 state them in °/s); the gain K = P Rᵀ (W + R P Rᵀ)⁻¹ does not depend on the unit.
constexpr double kBiasUnit = 100.0 * kRadToDeg;  // rad/s → 0.01 °/s

void rcf_require(bool ok, const char* field, const std::string& what) {
  if (!ok) throw std::invalid_argument(std::string("RcfParams.") + field + ": " + what);
}

bool rcf_positive_finite(double v) {
  return std::isfinite(v) && v > 0.0;
}

double wrap_pi(double a) {
  if (a > kPi) return a - 2.0 * kPi;
  if (a < -kPi) return a + 2.0 * kPi;
  return a;
}

// First-order gain of a time constant over one step.
double gain_from_tau(double tau_s, double dt_s) {
  if (tau_s <= 0.0) return 1.0;
  return 1.0 - std::exp(-dt_s / tau_s);
}

template <int N>
const typename LowPass<N>::Vec& filter(LowPass<N>& lp, const LowPassCoefficients& c,
                                       const typename LowPass<N>::Vec& x, double dt_s) {
  if (!lp.running) {
    // Start-up: the mean of the samples so far, then the Butterworth filter from its steady
    // state at that mean (no transient from a zero initial state).
    lp.sum += x;
    ++lp.init_count;
    lp.init_time_s += dt_s;
    lp.y = lp.sum / static_cast<double>(lp.init_count);
    if (lp.init_time_s >= c.tau_s) {
      lp.s0 = lp.y * (1.0 - c.b0);
      lp.s1 = lp.y * (c.b2 - c.a2);
      lp.running = true;
    }
    return lp.y;
  }
  lp.y = c.b0 * x + lp.s0;
  lp.s0 = c.b1 * x - c.a1 * lp.y + lp.s1;
  lp.s1 = c.b2 * x - c.a2 * lp.y;
  return lp.y;
}

Vec3 rotate(const Quat& q, const Vec3& v) {
  return q._transformVector(v);
}

}  // namespace

void LowPassCoefficients::update(double tau, double dt) {
  if (tau == tau_s && std::abs(dt - dt_s) <= 1e-6 * dt_s) return;
  tau_s = tau;
  dt_s = dt;
  // Second-order Butterworth with cut-off fc = √2 / (2π τ) (Laidig & Seel 2023, eq. 4), bilinear
  // transform with pre-warping.
  const double fc = std::sqrt(2.0) / (2.0 * kPi * tau);
  const double c = std::tan(kPi * fc * dt);
  const double d = c * c + std::sqrt(2.0) * c + 1.0;
  b0 = c * c / d;
  b1 = 2.0 * b0;
  b2 = b0;
  a1 = 2.0 * (c * c - 1.0) / d;
  a2 = (1.0 - std::sqrt(2.0) * c + c * c) / d;
}

void RcfParams::validate() const {
  rcf_require(b0_world_uT.allFinite() && b0_world_uT.head<2>().norm() > 0.0, "b0_world_uT",
              "must be finite with a horizontal part (it defines north)");
  const std::pair<const char*, double> positive[] = {
      {"tau_acc_s", tau_acc_s},
      {"tau_mag_s", tau_mag_s},
      {"gyro_range_rad_s", gyro_range_rad_s},
      {"max_dt_s", max_dt_s},
      {"rest_tau_s", rest_tau_s},
      {"rest_gyr_th_rad_s", rest_gyr_th_rad_s},
      {"rest_acc_th_mps2", rest_acc_th_mps2},
      {"bias_sigma_init", bias_sigma_init},
      {"bias_forgetting_s", bias_forgetting_s},
      {"bias_clip_rad_s", bias_clip_rad_s},
      {"bias_sigma_motion", bias_sigma_motion},
      {"bias_vertical_forgetting", bias_vertical_forgetting},
      {"bias_sigma_rest", bias_sigma_rest},
      {"mag_current_tau_s", mag_current_tau_s},
      {"mag_ref_tau_s", mag_ref_tau_s},
      {"mag_norm_th", mag_norm_th},
      {"mag_dip_th_rad", mag_dip_th_rad},
      {"mag_new_s", mag_new_s},
      {"mag_new_first_s", mag_new_first_s},
      {"mag_rejection_factor", mag_rejection_factor},
      {"hard_iron.tau_s", hard_iron.tau_s},
      {"hard_iron.min_coverage", hard_iron.min_coverage},
      {"hard_iron.max_residual", hard_iron.max_residual},
      {"hard_iron.update_interval_s", hard_iron.update_interval_s},
  };
  for (const auto& [field, v] : positive)
    rcf_require(rcf_positive_finite(v), field, "must be finite and > 0");
  const std::pair<const char*, double> non_negative[] = {
      {"rest_min_s", rest_min_s},
      {"mag_new_min_gyr_rad_s", mag_new_min_gyr_rad_s},
      {"mag_min_undisturbed_s", mag_min_undisturbed_s},
      {"mag_max_rejection_s", mag_max_rejection_s},
  };
  for (const auto& [field, v] : non_negative) {
    rcf_require(std::isfinite(v) && v >= 0.0, field, "must be finite and >= 0");
  }
}

void bind_params(RcfParams& p, ParamBinder& b) {
  b.bind("b0", p.b0_world_uT, "reference field NED x,y,z, uT (its heading defines north)");
  b.bind("tau_acc", p.tau_acc_s, "accelerometer low pass in the strapdown frame, s");
  b.bind("tau_mag", p.tau_mag_s, "heading correction time constant, s");
  b.bind("gyro_range", p.gyro_range_rad_s, "gyro range, rad/s: axes at or beyond it are clipped");
  b.bind("max_dt", p.max_dt_s, "longest accepted gyro step, s");
  b.bind("rest_tau", p.rest_tau_s, "rest detection low pass, s");
  b.bind("rest_gyr_th", p.rest_gyr_th_rad_s, "rest: |w - lp(w)| below this, rad/s");
  b.bind("rest_acc_th", p.rest_acc_th_mps2, "rest: |a - lp(a)| below this, m/s^2");
  b.bind("rest_min", p.rest_min_s, "rest: for at least this long, s");
  b.bind("bias_sigma_init", p.bias_sigma_init, "initial gyro-bias sigma, rad/s");
  b.bind("bias_forgetting", p.bias_forgetting_s, "time for the bias sigma to grow by 0.1 deg/s, s");
  b.bind("bias_clip", p.bias_clip_rad_s, "largest gyro bias and bias innovation, rad/s");
  b.bind("bias_sigma_motion", p.bias_sigma_motion, "bias measurement sigma in motion, rad/s");
  b.bind("bias_vertical_forgetting", p.bias_vertical_forgetting,
         "vertical bias weight in motion relative to the horizontal");
  b.bind("bias_sigma_rest", p.bias_sigma_rest, "bias measurement sigma at rest, rad/s");
  b.bind("mag_current_tau", p.mag_current_tau_s, "low pass of field norm and dip, s");
  b.bind("mag_ref_tau", p.mag_ref_tau_s, "reference norm and dip time constant, s");
  b.bind("mag_norm_th", p.mag_norm_th, "disturbed: norm off the reference by this fraction");
  b.bind("mag_dip_th", p.mag_dip_th_rad, "disturbed: dip off the reference by this, rad");
  b.bind("mag_new", p.mag_new_s, "a steady new field is accepted after this (turning), s");
  b.bind("mag_new_first", p.mag_new_first_s, "the same for the first reference, s");
  b.bind("mag_new_min_gyr", p.mag_new_min_gyr_rad_s, "turn rate that counts for acceptance, rad/s");
  b.bind("mag_min_undisturbed", p.mag_min_undisturbed_s, "undisturbed for this long: used, s");
  b.bind("mag_max_rejection", p.mag_max_rejection_s, "longest full rejection of a disturbance, s");
  b.bind("mag_rejection_factor", p.mag_rejection_factor,
         "after the full rejection the gain is divided by this");
  b.bind("hard_iron_online", p.hard_iron_online,
         "1: estimate a sensor-fixed hard iron online, 0: off");
  b.bind("hard_iron_tau", p.hard_iron.tau_s, "hard-iron fit forgetting time constant, s");
  b.bind("hard_iron_coverage", p.hard_iron.min_coverage,
         "hard iron accepted only with this lambda_min/lambda_max of the samples' scatter");
  b.bind("hard_iron_residual", p.hard_iron.max_residual,
         "hard iron accepted only with this RMS residual / radius or less");
}

Rcf::Rcf(const RcfParams& params) : params_(params) {
  params_.validate();
  b0_heading_rad_ = std::atan2(params_.b0_world_uT.y(), params_.b0_world_uT.x());
  bias_p0_ = std::pow(params_.bias_sigma_init * kBiasUnit, 2);
  // Process noise per second: the σ grows by 0.1 °/s over bias_forgetting_s.
  bias_v_per_s_ = std::pow(0.1 * 100.0, 2) / params_.bias_forgetting_s;
  motion_p_ = std::pow(params_.bias_sigma_motion * kBiasUnit, 2);
  rest_p_ = std::pow(params_.bias_sigma_rest * kBiasUnit, 2);
  reset(Quat::Identity(), Vec3::Zero());
}

void Rcf::reset(const Quat& q_wb, const Vec3& gyro_bias_rad_s) noexcept {
  state_ = RcfState{};
  state_.q_gyr = q_wb.normalized();
  state_.bias = gyro_bias_rad_s;
  state_.bias_p = Mat3::Identity() * bias_p0_;
  state_.hard_iron = HardIronTracker(params_.hard_iron);
  // The reference field's norm and dip are the first magnetic reference: the setup knows B0
  // (the truth's, or the rest phase's), so the heading is corrected from the first samples on
  // rather than only after a steady field has been seen while turning.
  const double b0_norm = params_.b0_world_uT.norm();
  state_.mag_ref_norm = b0_norm;
  state_.mag_ref_dip = std::asin(params_.b0_world_uT.z() / b0_norm);
  diag_ = Diagnostics{};
}

Quat Rcf::attitude() const noexcept {
  const double h = 0.5 * state_.delta_rad;
  const Quat q_delta(std::cos(h), 0.0, 0.0, std::sin(h));
  return (q_delta * state_.q_acc * state_.q_gyr).normalized();
}

std::optional<Mat3> Rcf::gyro_bias_covariance() const noexcept {
  return state_.bias_p / (kBiasUnit * kBiasUnit);
}

void Rcf::update_gyr(const Vec3& gyr_rad_s, double dt_s) noexcept {
  diag_.last_flags = 0;
  if (!gyr_rad_s.allFinite()) {
    ++diag_.rejected_gyr;
    diag_.raise(kFlagNonFinite);
    return;
  }
  if (!plausible_gyr(gyr_rad_s)) {
    ++diag_.rejected_gyr;
    diag_.raise(kFlagImplausible);
    return;
  }
  if (!(dt_s > 0.0) || dt_s > params_.max_dt_s) {  // also NaN
    ++diag_.rejected_gyr;
    diag_.raise(kFlagBadTimeStep);
    return;
  }
  Vec3 w = gyr_rad_s;
  const double range = params_.gyro_range_rad_s;
  if ((w.array().abs() >= range).any()) {
    w = w.cwiseMax(-range).cwiseMin(range);
    ++diag_.saturated_gyr;
    diag_.raise(kFlagGyroSaturated);
  }
  ++diag_.gyr_samples;
  state_.acc_dt_s += dt_s;
  state_.mag_dt_s += dt_s;
  state_.last_gyr_dt_s = dt_s;
  state_.last_gyr = w;

  // Rest detection: the gyro against its own low pass, and the low pass itself near zero bias.
  c_rest_gyr_.update(params_.rest_tau_s, dt_s);
  const Vec3& lp = filter(state_.rest_gyr_lp, c_rest_gyr_, w, dt_s);
  state_.rest_gyr_dev2 = (w - lp).squaredNorm();
  if (state_.rest_gyr_dev2 >= params_.rest_gyr_th_rad_s * params_.rest_gyr_th_rad_s ||
      (lp.array().abs() > params_.bias_clip_rad_s).any()) {
    state_.rest_s = 0.0;
    state_.rest = false;
  }

  const Vec3 rate = w - state_.bias;
  const double n = rate.norm();
  if (n > 1e-12) {
    const double half = 0.5 * n * dt_s;
    const double s = std::sin(half) / n;
    const Quat step(std::cos(half), s * rate.x(), s * rate.y(), s * rate.z());
    state_.q_gyr = (state_.q_gyr * step).normalized();
  }
}

void Rcf::detect_rest_acc(const Vec3& acc, double dt) noexcept {
  c_rest_acc_.update(params_.rest_tau_s, dt);
  const Vec3& lp = filter(state_.rest_acc_lp, c_rest_acc_, acc, dt);
  if ((acc - lp).squaredNorm() >= params_.rest_acc_th_mps2 * params_.rest_acc_th_mps2) {
    state_.rest_s = 0.0;
    state_.rest = false;
  } else {
    state_.rest_s += dt;
    if (state_.rest_s >= params_.rest_min_s) state_.rest = true;
  }
}

void Rcf::update_acc(const Vec3& acc_mps2) noexcept {
  diag_.last_flags = 0;
  if (!acc_mps2.allFinite()) {
    ++diag_.rejected_acc;
    diag_.raise(kFlagNonFinite);
    return;
  }
  if (!plausible_acc(acc_mps2)) {
    ++diag_.rejected_acc;
    diag_.raise(kFlagImplausible);
    return;
  }
  if (acc_mps2.squaredNorm() < 1e-12) {
    ++diag_.rejected_acc;
    diag_.raise(kFlagZeroVector);
    return;
  }
  // Step since the last accelerometer sample; before any gyro step, the last known gyro step.
  double dt = state_.acc_dt_s > 0.0 ? state_.acc_dt_s : state_.last_gyr_dt_s;
  state_.acc_dt_s = 0.0;
  ++diag_.acc_samples;
  detect_rest_acc(acc_mps2, dt);
  correct_inclination(acc_mps2, dt);
}

void Rcf::correct_inclination(const Vec3& acc, double dt) noexcept {
  c_acc_.update(params_.tau_acc_s, dt > 0.0 ? dt : 1e-3);
  // Specific force in I, low-passed there, then into E6: at rest it points up, −e3 in NED.
  const Vec3& lp = filter(state_.acc_lp, c_acc_, rotate(state_.q_gyr, acc), dt);
  const Vec3 down = -rotate(state_.q_acc, lp).normalized();  // should be +e3
  // Shortest rotation taking `down` onto e3: axis down × e3 = (d_y, −d_x, 0).
  const double qw = std::sqrt(std::max(0.0, (down.z() + 1.0) * 0.5));
  Quat corr(0.0, 1.0, 0.0, 0.0);  // `down` ≈ −e3: any half turn about a horizontal axis
  if (qw > 1e-6) corr = Quat(qw, 0.5 * down.y() / qw, -0.5 * down.x() / qw, 0.0);
  state_.q_acc = (corr * state_.q_acc).normalized();
  if (dt > 0.0) update_bias(down, dt);
}

void Rcf::update_bias(const Vec3& down, double dt) noexcept {
  const double clip = params_.bias_clip_rad_s;
  const Quat q6 = state_.q_acc * state_.q_gyr;
  Eigen::Matrix<double, 9, 1> r_flat;
  Eigen::Map<Mat3>(r_flat.data()) = q6.toRotationMatrix();
  const Mat3 r_now = Eigen::Map<Mat3>(r_flat.data());
  const Eigen::Vector2d rb = (r_now * state_.bias).head<2>();
  const Eigen::Matrix<double, 9, 1>& r_lp_flat = filter(state_.motion_r_lp, c_acc_, r_flat, dt);
  const Mat3 r_lp = Eigen::Map<const Mat3>(r_lp_flat.data());
  const Eigen::Vector2d rb_lp = filter(state_.motion_bias_lp, c_acc_, rb, dt);

  // Process noise: the bias may drift (the σ grows back, up to the initial σ).
  const double v = bias_v_per_s_ * dt;
  for (int i = 0; i < 3; ++i) {
    if (state_.bias_p(i, i) < bias_p0_) state_.bias_p(i, i) += v;
  }
  Vec3 e;
  Mat3 h;
  Vec3 w;
  if (state_.rest) {
    e = state_.rest_gyr_lp.y - state_.bias;
    h = Mat3::Identity();
    w.setConstant(rest_p_ * rest_p_ / v + rest_p_);
  } else {
    // The correction rate (rotation vector of the correction over dt) is the horizontal bias
    // error in the low-passed E6 frame (Laidig & Seel 2023, eq. 20).
    const Vec3 rb_now = r_lp * state_.bias;
    e = Vec3(-down.y() / dt + rb_lp.x() - rb_now.x(), down.x() / dt + rb_lp.y() - rb_now.y(),
             -rb_now.z());
    h = r_lp;
    const double wm = motion_p_ * motion_p_ / v + motion_p_;
    w = Vec3(wm, wm, wm / params_.bias_vertical_forgetting);
  }
  e = e.cwiseMax(-clip).cwiseMin(clip);
  // e is in rad/s, P in (0.01 °/s)²: K in units of P (H P Hᵀ + W)⁻¹ with e scaled alike.
  const Mat3 s = h * state_.bias_p * h.transpose() + Mat3(w.asDiagonal());
  const Mat3 k = state_.bias_p * h.transpose() * s.inverse();
  state_.bias += k * e;
  state_.bias_p -= k * h * state_.bias_p;
  state_.bias = state_.bias.cwiseMax(-clip).cwiseMin(clip);
}

void Rcf::detect_mag_disturbance(const Vec3& mag_e6, double dt) noexcept {
  const RcfParams& p = params_;
  const double n = mag_e6.norm();
  c_mag_.update(p.mag_current_tau_s, dt);
  const Eigen::Vector2d nd =
      filter(state_.mag_norm_dip_lp, c_mag_, Eigen::Vector2d(n, std::asin(mag_e6.z() / n)), dt);
  const double k_ref = gain_from_tau(p.mag_ref_tau_s, dt);
  RcfState& s = state_;
  if (std::abs(nd(0) - s.mag_ref_norm) < p.mag_norm_th * s.mag_ref_norm &&
      std::abs(nd(1) - s.mag_ref_dip) < p.mag_dip_th_rad) {
    s.mag_undisturbed_s += dt;
    if (s.mag_undisturbed_s >= p.mag_min_undisturbed_s) {
      s.mag_disturbed = false;
      s.mag_ref_norm += k_ref * (nd(0) - s.mag_ref_norm);
      s.mag_ref_dip += k_ref * (nd(1) - s.mag_ref_dip);
    }
  } else {
    s.mag_undisturbed_s = 0.0;
    s.mag_disturbed = true;
  }
  // A new field that stays steady while the sensor turns becomes the reference (a magnet moved
  // into place, or the first reference).
  if (s.mag_cand_norm > 0.0 &&
      std::abs(nd(0) - s.mag_cand_norm) < p.mag_norm_th * s.mag_cand_norm &&
      std::abs(nd(1) - s.mag_cand_dip) < p.mag_dip_th_rad) {
    if (s.rest_gyr_lp.y.norm() >= p.mag_new_min_gyr_rad_s) s.mag_cand_s += dt;
    s.mag_cand_norm += k_ref * (nd(0) - s.mag_cand_norm);
    s.mag_cand_dip += k_ref * (nd(1) - s.mag_cand_dip);
    if (s.mag_disturbed && (s.mag_cand_s >= p.mag_new_s ||
                            (s.mag_ref_norm == 0.0 && s.mag_cand_s >= p.mag_new_first_s))) {
      s.mag_ref_norm = s.mag_cand_norm;
      s.mag_ref_dip = s.mag_cand_dip;
      s.mag_disturbed = false;
      s.mag_undisturbed_s = p.mag_min_undisturbed_s;
    }
  } else {
    s.mag_cand_s = 0.0;
    s.mag_cand_norm = nd(0);
    s.mag_cand_dip = nd(1);
  }
}

double Rcf::heading_gain(double dt) noexcept {
  const RcfParams& p = params_;
  double k = gain_from_tau(p.tau_mag_s, dt);
  if (state_.mag_disturbed) {
    if (state_.mag_reject_s <= p.mag_max_rejection_s) {
      state_.mag_reject_s += dt;
      k = 0.0;
      diag_.raise(kFlagMagRejected);
    } else {
      k /= p.mag_rejection_factor;
    }
  } else {
    state_.mag_reject_s = std::max(state_.mag_reject_s - p.mag_rejection_factor * dt, 0.0);
  }
  // Fast start: the gain is at least 1/N for the N-th sample until tau_mag has passed.
  if (state_.k_mag_init > 0.0) {
    k = std::max(k, state_.k_mag_init);
    state_.k_mag_init = state_.k_mag_init / (state_.k_mag_init + 1.0);
    if (state_.k_mag_init * p.tau_mag_s < dt) state_.k_mag_init = 0.0;
  }
  return k;
}

void Rcf::update_mag(const Vec3& mag_uT) noexcept {
  diag_.last_flags = 0;
  if (!mag_uT.allFinite()) {
    ++diag_.rejected_mag;
    diag_.raise(kFlagNonFinite);
    return;
  }
  if (!plausible_mag(mag_uT)) {
    ++diag_.rejected_mag;
    diag_.raise(kFlagImplausible);
    return;
  }
  if (mag_uT.squaredNorm() < 1e-12) {
    ++diag_.rejected_mag;
    diag_.raise(kFlagZeroVector);
    return;
  }
  const double dt = state_.mag_dt_s > 0.0 ? state_.mag_dt_s : state_.last_gyr_dt_s;
  state_.mag_dt_s = 0.0;
  if (!(dt > 0.0)) return;  // no time base yet
  Vec3 m_body = mag_uT;
  if (params_.hard_iron_online != 0.0) {
    state_.hard_iron.add(mag_uT, dt);
    m_body -= state_.hard_iron.offset();
  }
  const Vec3 m = rotate(state_.q_acc * state_.q_gyr, m_body);
  detect_mag_disturbance(m, dt);
  // Heading of the horizontal field in E6, against the reference's heading.
  const double err = wrap_pi(b0_heading_rad_ - std::atan2(m.y(), m.x()) - state_.delta_rad);
  const double k = heading_gain(dt);
  state_.delta_rad = wrap_pi(state_.delta_rad + k * err);
  ++diag_.mag_samples;
}

}  // namespace imurig::est
