// Machinery shared by the three error-state Kalman filters (eskf, eskf-adaptive, eskf-lever):
// common parameters, the state layout, gyro propagation, the Kalman correction with error
// injection and reset, the accelerometer de-weighting, the heading-only magnetometer update and
// the re-initialisation monitor. Each filter is a thin composition of these pieces.
//
// Error state (Solà 2017 §5–§7): δx = [δθ, δb (, δr)], LOCAL attitude error q_true = q ⊗ Exp(δθ).
// Everything here is fixed-size and allocation-free; nothing in the hot path throws.
#pragma once

#include <Eigen/Core>
#include <array>
#include <cmath>
#include <cstdint>
#include <limits>
#include <string_view>

#include "estimators/diagnostics.hpp"
#include "estimators/eskf_models.hpp"
#include "estimators/param_binder.hpp"
#include "estimators/plausibility.hpp"
#include "estimators/quaternion.hpp"
#include "estimators/sensor_noise.hpp"
#include "estimators/types.hpp"

namespace imurig::est {

/// Defaults derived from the paper's noise (sensor_noise.hpp; docs/conventions.md,
/// "Reading the paper's Tables 1–3").
/// Gyro white-noise density with the register rounding added: per-sample σ² = N²/Δt + LSB²/12,
/// expressed again as a density √(N² + LSB² Δt / 12), Δt = 0.01 s.
Vec3 eskf_default_gyro_noise();
/// Per-sample accelerometer σ (m/s², largest axis): per_sample_sigma(paper N, 0.01 s, 0.01 m/s²).
double eskf_default_acc_sigma();
/// Per-sample magnetometer σ (µT): √(0.3² + (1/16)²/12).
double eskf_default_mag_sigma();

/// Parameters shared by all three filters (SI units; the magnetic field in µT).
struct EskfBaseParams {
  /// Gyro white-noise density N per axis, rad/s/√Hz: Q_θ = N² dt per step.
  Vec3 gyro_noise = eskf_default_gyro_noise();
  /// Gyro bias random walk K per axis, rad/s²/√Hz: Q_b = K² dt per step (paper Table 2 RRW).
  Vec3 gyro_bias_walk = paper_noise().gyro_bias_walk;
  /// Per-sample accelerometer white-noise σ, m/s² (all axes).
  double acc_sigma = eskf_default_acc_sigma();
  /// Per-sample magnetometer white-noise σ, µT (all axes).
  double mag_sigma = eskf_default_mag_sigma();
  /// Earth field in the NED world frame, µT (only its direction is used).
  Vec3 b0 = Vec3(5.0, 8.0, 18.5);
  /// Initial attitude σ, rad per axis. 1 rad: the paper's q0 = identity is uninformed.
  double init_attitude_sigma = 1.0;
  /// Initial gyro-bias σ, rad/s per axis (0.5 °/s).
  double init_bias_sigma = 0.5 * kDegToRad;
  /// Largest gyro bias the filter may believe, rad/s per axis (5 °/s, five times the BNO055's
  /// ±1 °/s zero-rate offset, docs/module-hardware.md). While a gross initial error is corrected,
  /// the cross-covariance hands part of each correction to the bias (0.5 rad/s from a start
  /// 100° off, which then took 40 s to unlearn and left 1.2° of heading after 30 s at rest);
  /// the estimate is kept within the physically possible range instead.
  double gyro_bias_max = 5.0 * kDegToRad;
  /// Gyro measurement range, rad/s: an axis at or beyond it is saturated (clipped).
  double gyro_range = kGyroRangeRadS;
  /// Assumed σ of the true rate beyond the range on a saturated axis, rad/s (0.5 × range): the
  /// clipped step adds (excess · dt)² to that axis' attitude variance instead of being dropped.
  double gyro_saturation_excess = 0.5 * kGyroRangeRadS;
  /// Re-initialisation (documented in eskf.hpp): at a measured rotation rate below reset_rate
  /// (rad/s), with ‖a‖ within reset_norm_tol (fraction) of g, an accelerometer direction (eskf:
  /// also a magnetometer heading) further than reset_angle (rad) and 5 σ from the prediction
  /// for reset_time (s) resets the attitude from the q-method. reset_angle ≥ π disables it.
  double reset_rate = 0.2;
  double reset_angle = 0.1;
  double reset_time = 1.0;
  double reset_norm_tol = 0.05;

  /// Throws std::invalid_argument naming `filter` and the offending field.
  void validate_base(std::string_view filter) const;
};

/// Binds the shared keys: gyro_noise, gyro_bias_walk, acc_sigma, mag_sigma, b0,
/// init_attitude_sigma, init_bias_sigma, gyro_bias_max, gyro_range, gyro_saturation_excess,
/// reset_rate, reset_angle, reset_time, reset_norm_tol.
void bind_base_params(EskfBaseParams& p, ParamBinder& binder);

/// A run of consecutive inconsistent samples (re-initialisation monitor).
struct InconsistencyStreak {
  bool active = false;
  double since_s = 0.0;
};

/// Filter memory besides nominal state and covariance, so that state() / set_state() checkpoint
/// a filter and resume it bit-exactly.
struct EskfMemory {
  double time_s = 0.0;        // sum of accepted gyro dt since reset (the filter's state time)
  Vec3 omega = Vec3::Zero();  // latest bias-corrected, clipped rate ω = ω_m − b (rad/s)
  Vec3 rate = Vec3::Zero();   // latest clipped measured rate ω_m (rad/s)
  bool have_gyro = false;
  Vec3 rate_lp1 = Vec3::Zero();  // two-stage low-pass of ω_m for the smoothed ω̇ (eskf-lever)
  Vec3 rate_lp2 = Vec3::Zero();
  Vec3 acc_dir = Vec3::Zero();  // latest valid accelerometer direction and norm (m/s²)
  double acc_norm = 0.0;
  double acc_time_s = 0.0;
  bool have_acc = false;
  Vec3 mag_dir = Vec3::Zero();  // latest accepted magnetometer direction
  double mag_time_s = 0.0;
  bool have_mag = false;
  double excess_res = 0.0;   // low-passed residual energy beyond the expected (m²/s⁴)
  double excess_norm = 0.0;  // low-passed norm-mismatch energy beyond the expected (m²/s⁴)
  double excess_time_s = 0.0;
  bool have_excess = false;
  Vec3 bias_prior = Vec3::Zero();  // the bias given to reset(); re-initialisation restarts there
  InconsistencyStreak acc_streak;  // re-initialisation monitors
  InconsistencyStreak mag_streak;
  // Acquisition (eskf): covariance inflation is allowed only until the gravity residual has
  // stayed consistent for kAcquisitionHoldS after reset(). Later large innovations (e.g. after
  // fast motion, when the bias is off) must be learned through the normal gain, not absorbed by
  // an inflated attitude covariance that leaves the bias wrong.
  bool acquired = false;
  double consistent_since_s = -1.0;  // state time since which the residual is consistent
};

/// Nominal state, covariance and memory. N = 6: [δθ, δb]; N = 9: [δθ, δb, δr].
template <int N>
struct EskfStateT {
  static_assert(N == 6 || N == 9, "error state is [δθ, δb] or [δθ, δb, δr]");
  Quat q_wb = Quat::Identity();
  Vec3 gyro_bias = Vec3::Zero();  // rad/s
  Vec3 lever_arm = Vec3::Zero();  // m, body frame; estimated only when N == 9
  Eigen::Matrix<double, N, N> covariance = Eigen::Matrix<double, N, N>::Identity();
  EskfMemory memory;
};

namespace eskf_detail {

/// Gyro sample checks and clipping. Returns false (sample ignored, flagged, counted) for
/// non-finite values or dt ≤ 0. A saturated axis is clipped to ±range and its variance rate
/// (excess², rad²/s²) returned in `saturation_var`.
bool sanitize_gyro(const Vec3& gyr, double dt, const EskfBaseParams& p, Diagnostics& diag,
                   Vec3& clipped, Vec3& saturation_var) noexcept;

/// Finite, plausible (|v_i| ≤ bound, plausibility.hpp) and non-zero (norm ≥ 1e-6 m/s² or µT);
/// raises and counts otherwise.
bool check_vector(const Vec3& v, double bound, Diagnostics& diag, std::uint64_t& rejected) noexcept;

/// q_wb ⊗ Exp(−δθ) that rotates the predicted gravity direction onto the measured one by the
/// smallest rotation (tilt-only re-initialisation when no magnetometer is available).
Quat tilt_to(const Quat& q_wb, const Vec3& acc_dir) noexcept;

/// Remembers a valid accelerometer / magnetometer sample for the re-initialisation.
void record_acc(EskfMemory& m, const Vec3& acc) noexcept;
void record_mag(EskfMemory& m, const Vec3& mag) noexcept;

/// Nearly at rest, so that the accelerometer sees gravity only: measured rate below reset_rate
/// and the latest ‖a‖ within reset_norm_tol of g.
bool quiet(const EskfMemory& m, const EskfBaseParams& p) noexcept;

/// Feeds one sample to a streak; true when it has been inconsistent for reset_time. A sample is
/// inconsistent when the filter is quiet and the measured direction is further than reset_angle
/// and 5 σ (σ² = `angle_var`, the filter's own variance of that angle) from the prediction.
bool streak_due(InconsistencyStreak& streak, const EskfMemory& m, const EskfBaseParams& p,
                double angle, double angle_var) noexcept;

/// Attitude for a re-initialisation from the latest samples (each at most 0.5 s old: below the
/// default reset_rate the body turns by at most 0.1 rad meanwhile): the q-method
/// (two_vector_attitude, weights 1/σ² of the normalised vectors) on accelerometer and
/// magnetometer, else the smallest tilt onto the accelerometer (tilt_to). False when neither
/// is possible.
bool reinit_attitude(const Quat& q_wb, const EskfMemory& m, const EskfBaseParams& p,
                     const Vec3& b0_unit, Quat& q_new) noexcept;

/// Squared disturbance d² (m²/s⁴) of the de-weighting (eskf-adaptive, eskf-lever; see
/// eskf_adaptive.hpp): the per-sample excess energies are low-passed with time constant tau_s
/// (first order, exact for the time since the previous accelerometer sample) and d² is the
/// larger of the two, at least 0.
double disturbance_sq(EskfMemory& m, double excess_res, double excess_norm, double tau_s) noexcept;

template <int N>
using MatN = Eigen::Matrix<double, N, N>;
template <int N>
using VecN = Eigen::Matrix<double, N, 1>;

/// Initial covariance: blkdiag(σ_θ² I, σ_b² I (, σ_r² I)).
template <int N>
MatN<N> initial_covariance(const EskfBaseParams& p, double lever_sigma) {
  VecN<N> d;
  d.template head<3>().setConstant(p.init_attitude_sigma * p.init_attitude_sigma);
  d.template segment<3>(3).setConstant(p.init_bias_sigma * p.init_bias_sigma);
  if constexpr (N == 9) d.template tail<3>().setConstant(lever_sigma * lever_sigma);
  return d.asDiagonal();
}

/// Repairs a lost positive diagonal (non-finite or ≤ 0 entry): that state's row and column are
/// cleared and its initial variance restored; a non-finite entry anywhere (seen through the sum,
/// one reduction) restores the whole initial covariance. P itself is kept exactly symmetric by
/// construction (every update writes one triangle of blocks and mirrors it; diagonal blocks are
/// symmetrised), so no full symmetrisation pass is needed. Returns true when it repaired.
template <int N>
bool repair_covariance(MatN<N>& p, const MatN<N>& p_init) noexcept {
  if (!std::isfinite(p.sum())) {
    p = p_init;
    return true;
  }
  bool repaired = false;
  for (int i = 0; i < N; ++i) {
    if (p(i, i) > 0.0) continue;
    p.row(i).setZero();
    p.col(i).setZero();
    p(i, i) = p_init(i, i);
    repaired = true;
  }
  return repaired;
}

/// One gyro step (paper eqs. (1)–(2), Solà §7.2): nominal q ← q ⊗ Exp(ω dt), ω = ω_m − b;
/// P ← F P Fᵀ + Q with F = I except F_θθ = Exp(ω dt)ᵀ and F_θb = −J_r(ω dt) dt, exploiting the
/// 3×3 block structure (only the θ rows and columns change).
/// Q = diag(N² dt + saturation, K² dt (, σ_rw² dt)).
template <int N>
bool propagate(EskfStateT<N>& s, Diagnostics& diag, const EskfBaseParams& p, const Vec3& gyr,
               double dt, double lever_walk_var_rate, double omega_dot_tau) noexcept {
  diag.last_flags = 0;
  Vec3 clipped;
  Vec3 saturation_var;
  if (!sanitize_gyro(gyr, dt, p, diag, clipped, saturation_var)) return false;

  const Vec3 omega = clipped - s.gyro_bias;
  const eskf_models::RotationStep step = eskf_models::rotation_step(omega * dt);
  // P ← F P Fᵀ by 3×3 blocks (b and r rows of F are identity rows), with A = F_θθ = Exp(ω dt)ᵀ
  // and B = F_θb = −J_r(ω dt) dt (eskf_models::error_transition, written out here):
  //   X = A P_θb + B P_bb = P'_θb,  P'_θθ = (A P_θθ + B P_bθ) Aᵀ + X Bᵀ,  P'_θr = A P_θr + B P_br.
  MatN<N>& pm = s.covariance;
  const auto a = step.rotation.transpose();
  const Mat3 b = -dt * step.right_jacobian;
  const Mat3 p_tb = pm.template block<3, 3>(0, 3);
  const Mat3 x = a * p_tb + b * pm.template block<3, 3>(3, 3);
  const Mat3 y = a * pm.template block<3, 3>(0, 0) + b * p_tb.transpose();
  Mat3 p_tt = y * a.transpose() + x * b.transpose();
  for (int i = 0; i < 3; ++i) {
    p_tt(i, i) += (p.gyro_noise[i] * p.gyro_noise[i] + saturation_var[i] * dt) * dt;
    pm(3 + i, 3 + i) += p.gyro_bias_walk[i] * p.gyro_bias_walk[i] * dt;
  }
  pm.template block<3, 3>(0, 0) = 0.5 * (p_tt + p_tt.transpose());
  pm.template block<3, 3>(0, 3) = x;
  pm.template block<3, 3>(3, 0) = x.transpose();
  if constexpr (N == 9) {
    const Mat3 p_tr = a * pm.template block<3, 3>(0, 6) + b * pm.template block<3, 3>(3, 6);
    pm.template block<3, 3>(0, 6) = p_tr;
    pm.template block<3, 3>(6, 0) = p_tr.transpose();
    pm.template block<3, 3>(6, 6).diagonal().array() += lever_walk_var_rate * dt;
  }

  s.q_wb = eskf_models::propagate_attitude(s.q_wb, step);

  EskfMemory& m = s.memory;
  if (omega_dot_tau > 0.0) {
    // Two cascaded first-order low-passes of ω_m, each with time constant τ, solved exactly
    // for the zero-order-held input (so sub-stepped gyro calls give the same result as one).
    // ω̇ ≈ (lp1 − lp2)/τ is the derivative of lp2: transfer s/(τs + 1)² (see eskf_lever.hpp).
    if (!m.have_gyro) {
      m.rate_lp1 = clipped;
      m.rate_lp2 = clipped;
    } else {
      const double e = std::exp(-dt / omega_dot_tau);
      const Vec3 u = m.rate_lp1 - clipped;
      const Vec3 v = m.rate_lp2 - clipped;
      m.rate_lp1 = clipped + e * u;
      m.rate_lp2 = clipped + e * (v + (dt / omega_dot_tau) * u);
    }
  }
  m.omega = omega;
  m.rate = clipped;
  m.have_gyro = true;
  m.time_s += dt;
  ++diag.gyr_samples;
  return true;
}

inline constexpr double kNoInflation = std::numeric_limits<double>::infinity();

/// A linearised measurement y ≈ H δx + v with isotropic noise, v ~ N(0, r I): H (M×C) has
/// nonzero entries only in the first C error states. U = P Hᵀ and tr(H P Hᵀ) are computed once
/// with the prior P (the de-weighting needs the trace before it can choose r).
template <int N, int M, int C>
struct Measurement {
  Eigen::Matrix<double, M, C> h;
  Eigen::Matrix<double, M, 1> y;
  Eigen::Matrix<double, N, M> u;  // P Hᵀ
  double hph_trace = 0.0;         // tr(H P Hᵀ)
  double null_sq = 0.0;           // squared residual in directions H cannot see (for the NIS)
};

template <int N, int M, int C>
Measurement<N, M, C> measurement(const MatN<N>& pm, const Eigen::Matrix<double, M, C>& h,
                                 const Eigen::Matrix<double, M, 1>& y) noexcept {
  Measurement<N, M, C> z;
  z.h = h;
  z.y = y;
  z.u = pm.template leftCols<C>().lazyProduct(h.transpose());  // no GEMM path for 9×9
  z.hph_trace = 0.0;
  for (int i = 0; i < M; ++i) z.hph_trace += h.row(i).dot(z.u.col(i).template head<C>());
  return z;
}

/// A direction measurement with H_θ = [h]× (eskf's accelerometer and magnetometer, the
/// eskf-adaptive accelerometer): [h]× has rank 2, so with isotropic noise the update is exactly
/// the same in the orthonormal basis (e1, e2, ĥ) of the measurement space, whose ĥ row of H is
/// zero. Only the two rows e_kᵀ[h]× = (e_k × h)ᵀ are processed (a third less work); the ĥ part of
/// the residual only enters the NIS.
template <int N>
Measurement<N, 2, 3> direction_measurement(const MatN<N>& pm, const Vec3& h,
                                           const Vec3& y) noexcept {
  const Vec3 h_unit = h.normalized();
  // e1 ⊥ h from the body axis least aligned with h, e2 = ĥ × e1.
  Vec3 a = Vec3::Zero();
  int i_min = 0;
  h_unit.cwiseAbs().minCoeff(&i_min);
  a[i_min] = 1.0;
  const Vec3 e1 = h_unit.cross(a).normalized();
  const Vec3 e2 = h_unit.cross(e1);
  Eigen::Matrix<double, 2, 3> hm;
  hm.row(0) = e1.cross(h).transpose();
  hm.row(1) = e2.cross(h).transpose();
  Measurement<N, 2, 3> z = measurement<N, 2, 3>(pm, hm, Eigen::Vector2d(e1.dot(y), e2.dot(y)));
  const double along = h_unit.dot(y);
  z.null_sq = along * along;
  return z;
}

/// Kalman correction, error injection and reset (Solà §6.2–§6.3), with the M rows of an
/// isotropic-noise measurement processed one after the other (sequential processing is exact
/// for uncorrelated noise and needs no matrix inverse). Per row i, with U = P Hᵀ kept current:
///   s = h_i U_i + r,  w = U_i/√s,  δx += w (y_i − h_i δx)/√s,  P ← P − w wᵀ,  U_j −= w (h_j w)
/// (the standard form P − K S Kᵀ; w wᵀ is exactly symmetric, so P stays symmetric; the gain is
/// the optimum for this P, so the Joseph form would only differ by round-off, which the
/// diagonal check absorbs). NIS = Σ (y_i − h_i δx)²/s (+ null_sq/r). Then
///   q ← q ⊗ Exp(δθ), b ← b + δb (, r ← r + δr),
///   P ← G P Gᵀ, G = blkdiag(I − ½[δθ]×, I (, I)) (Solà eq. 287).
/// Attitude-covariance inflation (flagged kFlagAttitudeInflated): when the filter is quiet
/// (nearly at rest) and the NIS exceeds `inflate_nis` (eskf only; +inf disables), P_θθ is
/// inconsistent with the error the measurement shows (tens of degrees with P already
/// collapsed, as after a start from q0 = identity, where the first linearised updates shrink P
/// long before the error is gone). Left alone, the filter creeps towards the measurement with
/// gain 1/n and, through the cross-covariance, teaches the bias tens of °/s that take a minute to
/// unlearn. So the update is redone from the prior with P_θθ raised by β I,
/// β = (‖y‖² − tr S)/tr(H_θ H_θᵀ), the isotropic attitude variance that makes the innovation
/// consistent: the attitude is then corrected at once, and the bias gain stays small. The
/// de-weighting filters do not use it: at rest a sudden horizontal acceleration (‖a‖ stays
/// within a few % of g) looks exactly like an attitude error, and it must be de-weighted, not
/// believed; they rely on the persistence test of the re-initialisation instead.
/// Returns false, leaving the state untouched, if some s ≤ 0 or the correction is not finite.
template <int N, int M, int C>
bool kalman_correct(EskfStateT<N>& s, Diagnostics& diag, const EskfBaseParams& p,
                    const MatN<N>& p_init, Measurement<N, M, C> z, double r,
                    double inflate_nis) noexcept {
  MatN<N>& pm = s.covariance;
  const MatN<N> prior = pm;
  VecN<N> dx;
  const auto run = [&]() -> double {
    dx.setZero();
    double nis = z.null_sq / r;
    for (int i = 0; i < M; ++i) {
      const double si = z.h.row(i).dot(z.u.col(i).template head<C>()) + r;
      if (!(si > 0.0)) return -1.0;
      const double inv_sqrt = 1.0 / std::sqrt(si);
      const double innov = z.y[i] - z.h.row(i).dot(dx.template head<C>());
      const VecN<N> w = z.u.col(i) * inv_sqrt;
      dx += w * (innov * inv_sqrt);
      nis += innov * innov / si;
      pm.noalias() -= w * w.transpose();
      for (int j = i + 1; j < M; ++j) {
        z.u.col(j) -= w * z.h.row(j).dot(w.template head<C>());
      }
    }
    return nis;
  };
  double nis = run();
  if (nis > inflate_nis && quiet(s.memory, p)) {
    const double h_theta_sq = z.h.template leftCols<3>().squaredNorm();
    const double beta = (z.y.squaredNorm() + z.null_sq - z.hph_trace - M * r) / h_theta_sq;
    if (beta > 0.0) {
      pm = prior;
      pm.template topLeftCorner<3, 3>().diagonal().array() += beta;
      z.u = pm.template leftCols<C>().lazyProduct(z.h.transpose());
      nis = run();
      diag.raise(kFlagAttitudeInflated);
    }
  }
  if (nis < 0.0 || !std::isfinite(dx.sum())) {
    pm = prior;
    return false;
  }

  const Vec3 dtheta = dx.template head<3>();
  s.q_wb = (s.q_wb * eskf_models::exp_quat(dtheta)).normalized();
  s.gyro_bias = (s.gyro_bias + dx.template segment<3>(3))
                    .cwiseMax(-p.gyro_bias_max)
                    .cwiseMin(p.gyro_bias_max);
  if constexpr (N == 9) s.lever_arm += dx.template tail<3>();

  // G P Gᵀ touches only the θ rows and columns: P_θθ ← G P_θθ Gᵀ, P_θx ← G P_θx (mirrored).
  const Mat3 g = Mat3::Identity() - 0.5 * skew(dtheta);
  const Mat3 p_tt = g * pm.template topLeftCorner<3, 3>() * g.transpose();
  pm.template topLeftCorner<3, 3>() = 0.5 * (p_tt + p_tt.transpose());
  const Eigen::Matrix<double, 3, N - 3> p_tx = g * pm.template topRightCorner<3, N - 3>();
  pm.template topRightCorner<3, N - 3>() = p_tx;
  pm.template bottomLeftCorner<N - 3, 3>() = p_tx.transpose();

  if (repair_covariance<N>(pm, p_init)) diag.raise(kFlagCovarianceRepaired);
  return true;
}

/// Re-initialisation: new attitude with its initial variance; the bias restarts from its prior
/// (the value given to reset()) with its initial variance, because an attitude that was
/// inconsistent for reset_time has corrupted it through the cross-covariance (a 180° start
/// drives the bias to ~200 °/s within 0.5 s); the lever arm (N = 9) is kept, since it is
/// learnt only in motion, when re-initialisation never fires. Cross-covariances are cleared.
template <int N>
void reinitialise(EskfStateT<N>& s, Diagnostics& diag, const Quat& q_new,
                  const MatN<N>& p_init) noexcept {
  s.q_wb = q_new;
  s.gyro_bias = s.memory.bias_prior;
  MatN<N>& pm = s.covariance;
  pm.template topRows<6>().setZero();
  pm.template leftCols<6>().setZero();
  pm.template topLeftCorner<6, 6>() = p_init.template topLeftCorner<6, 6>();
  s.memory.acc_streak = InconsistencyStreak{};
  s.memory.mag_streak = InconsistencyStreak{};
  s.memory.excess_res = 0.0;
  s.memory.excess_norm = 0.0;
  diag.raise(kFlagReinitialised);
}

/// Angle between two unit vectors and the filter's variance of it for H_θ = [h]×.
template <int N>
void direction_mismatch(const EskfStateT<N>& s, const Vec3& h, const Vec3& measured, double& angle,
                        double& angle_var) noexcept {
  angle = std::atan2(h.cross(measured).norm(), h.dot(measured));
  const Mat3 hx = skew(h);
  angle_var = (hx * s.covariance.template topLeftCorner<3, 3>() * hx.transpose()).trace();
}

/// Accelerometer re-initialisation monitor (all three filters), after record_acc. Returns true
/// when it reset the attitude (the sample is then consumed by the reset).
template <int N>
bool check_reinit_acc(EskfStateT<N>& s, Diagnostics& diag, const EskfBaseParams& p,
                      const Vec3& b0_unit, const MatN<N>& p_init) noexcept {
  if (!quiet(s.memory, p)) {  // cheap test first: the monitor costs nothing in motion
    s.memory.acc_streak.active = false;
    return false;
  }
  double angle = 0.0;
  double angle_var = 0.0;
  direction_mismatch<N>(s, eskf_models::gravity_direction(s.q_wb), s.memory.acc_dir, angle,
                        angle_var);
  if (!streak_due(s.memory.acc_streak, s.memory, p, angle, angle_var)) return false;
  Quat q_new;
  if (!reinit_attitude(s.q_wb, s.memory, p, b0_unit, q_new)) return false;
  reinitialise<N>(s, diag, q_new, p_init);
  return true;
}

/// Magnetometer re-initialisation monitor (eskf's full-vector update only: the heading-only
/// update is linear in the heading, so it cannot get stuck, and a magnetic disturbance must
/// never re-initialise the heading-only filters). The mismatch is the heading of the measured
/// field's horizontal projection against B0's (the direction angle understates a heading error
/// by sin(dip), 0.4 for the default B0). After record_mag.
template <int N>
bool check_reinit_mag(EskfStateT<N>& s, Diagnostics& diag, const EskfBaseParams& p,
                      const Vec3& b0_unit, double b0_heading, const MatN<N>& p_init) noexcept {
  if (!quiet(s.memory, p)) {
    s.memory.mag_streak.active = false;
    return false;
  }
  const double angle = std::abs(
      eskf_models::wrap_pi(b0_heading - eskf_models::measured_heading(s.q_wb, s.memory.mag_dir)));
  const Eigen::Matrix<double, 1, 3> h = eskf_models::heading_jacobian(s.q_wb);
  const double angle_var = h * s.covariance.template topLeftCorner<3, 3>() * h.transpose();
  if (!streak_due(s.memory.mag_streak, s.memory, p, angle, angle_var)) return false;
  Quat q_new;
  if (!reinit_attitude(s.q_wb, s.memory, p, b0_unit, q_new)) return false;
  reinitialise<N>(s, diag, q_new, p_init);
  return true;
}

/// Heading-only magnetometer update (eskf-adaptive, eskf-lever): scalar innovation
/// y = wrap(ψ_B0 − ψ_m(q)), H_θ = e3ᵀ R(q) (eskf_models::heading_jacobian),
/// R = (σ_m / ‖B0_h‖)² + leak P_θθ leakᵀ (the tilt sensitivity H drops, see below).
/// Gated on |‖m‖ − ‖B0‖| > norm_gate · ‖B0‖ and on a horizontal projection below 0.2 ‖B0_h‖
/// (heading undefined), both flagged kFlagMagRejected.
template <int N>
void heading_update(EskfStateT<N>& s, Diagnostics& diag, const EskfBaseParams& p,
                    const MatN<N>& p_init, double b0_norm, double b0_heading, double b0_horizontal,
                    double norm_gate, const Vec3& mag) noexcept {
  diag.last_flags = 0;
  if (!check_vector(mag, kMaxPlausibleMagUt, diag, diag.rejected_mag)) return;
  const double norm = mag.norm();
  const Vec3 m_world = s.q_wb * mag;
  const double horizontal = std::hypot(m_world.x(), m_world.y()) * (b0_norm / norm);
  if (std::abs(norm - b0_norm) > norm_gate * b0_norm || horizontal < 0.2 * b0_horizontal) {
    diag.raise(kFlagMagRejected);
    ++diag.rejected_mag;
    return;
  }
  record_mag(s.memory, mag);

  const Eigen::Matrix<double, 1, 3> h = eskf_models::heading_jacobian(s.q_wb);
  // The measured heading also moves with the tilt (exact Jacobian, measured_heading_jacobian);
  // H drops that part on purpose, so its effect is measurement noise instead: leak P_θθ leakᵀ.
  // While the tilt is still uncertain (start-up) the heading update is weak accordingly, and a
  // tilt that is corrected later does not leave a heading step behind for the z bias to learn.
  const Eigen::Matrix<double, 1, 3> leak = eskf_models::measured_heading_jacobian(s.q_wb, mag) - h;
  const double sigma_psi = p.mag_sigma / b0_horizontal;
  const double r =
      sigma_psi * sigma_psi + leak * s.covariance.template topLeftCorner<3, 3>() * leak.transpose();
  Eigen::Matrix<double, 1, 1> y;
  y(0) = eskf_models::wrap_pi(b0_heading - std::atan2(m_world.y(), m_world.x()));
  if (kalman_correct<N, 1, 3>(s, diag, p, p_init, measurement<N, 1, 3>(s.covariance, h, y), r,
                              kNoInflation)) {
    ++diag.mag_samples;
  } else {
    diag.raise(kFlagMagRejected);
    ++diag.rejected_mag;
  }
}

/// Accelerometer update with the un-normalised model h = −g Rᵀe3 (+ ω×(ω×r) + ω̇×r when N = 9)
/// and the disturbance de-weighting (eskf-adaptive, eskf-lever; see eskf_adaptive.hpp).
struct RobustAccConfig {
  double gain = 1.0;             // c in σ² = σ_model² + (c·d)²
  double tau_s = 0.2;            // low-pass time constant of the disturbance energy
  double sigma_max = 3.0;        // cap on the inflated σ, m/s²
  double omega_dot_tau = 0.0;    // > 0: lever model with the smoothed ω̇
  double omega_dot_sigma = 0.0;  // noise σ of the smoothed ω̇ per axis, rad/s²
};

/// The smoothed ω̇ for the lever model, gated to zero at noise level. A noisy ω̇ is a noisy
/// regressor (errors in variables) whose noise is correlated with the attitude error (both come
/// from the same gyro noise): used as is, ω̇ × r makes the lever arm look observable at rest and
/// drags it by centimetres. So |ω̇| below 3√3 σ (3 σ per axis) counts as zero, above 6√3 σ as
/// itself, with a smoothstep between (0.40 and 0.80 rad/s² at the default τ; a table ramp of
/// 180 °/s² = π rad/s² passes unchanged).
inline Vec3 gated_omega_dot(const EskfMemory& m, const RobustAccConfig& cfg) noexcept {
  const Vec3 w = (m.rate_lp1 - m.rate_lp2) / cfg.omega_dot_tau;
  const double lo = 3.0 * std::sqrt(3.0) * cfg.omega_dot_sigma;
  const double x = (w.norm() - lo) / lo;  // 0 at 3√3 σ, 1 at 6√3 σ
  if (!(x > 0.0)) return Vec3::Zero();
  if (x >= 1.0) return w;
  return w * (x * x * (3.0 - 2.0 * x));
}

template <int N>
void robust_acc_update(EskfStateT<N>& s, Diagnostics& diag, const EskfBaseParams& p,
                       const Vec3& b0_unit, const MatN<N>& p_init, const RobustAccConfig& cfg,
                       double model_var, const Vec3& acc) noexcept {
  diag.last_flags = 0;
  if (!check_vector(acc, kMaxPlausibleAccMps2, diag, diag.rejected_acc)) return;
  record_acc(s.memory, acc);
  if (check_reinit_acc<N>(s, diag, p, b0_unit, p_init)) {
    ++diag.acc_samples;
    return;
  }

  // eskf-lever: full 3×9 H (no rank deficiency); eskf-adaptive: H_θ = [h]×, two rows.
  Vec3 h;
  const auto z = [&] {
    if constexpr (N == 9) {
      const Vec3 omega_dot = gated_omega_dot(s.memory, cfg);
      h = eskf_models::lever_specific_force(s.q_wb, s.memory.omega, omega_dot, s.lever_arm,
                                            kGravity);
      const eskf_models::LeverJacobians j =
          eskf_models::lever_jacobians(s.q_wb, s.memory.omega, omega_dot, s.lever_arm, kGravity);
      Eigen::Matrix<double, 3, 9> hm;
      hm << j.theta, j.bias, j.lever;
      return measurement<9, 3, 9>(s.covariance, hm, Vec3(acc - h));
    } else {
      h = kGravity * eskf_models::gravity_direction(s.q_wb);
      return direction_measurement<N>(s.covariance, h, Vec3(acc - h));
    }
  }();
  const Vec3 y = acc - h;

  // Excess energies: what the residual and the norm mismatch carry beyond their expectation
  // under the model (sensor noise plus the filter's own uncertainty, tr(HPHᵀ + σ² I)). Noise
  // alone averages to zero in the low-pass; each sample is floored at −3σ² so that a large P
  // (start-up) cannot bank "negative disturbance".
  const double floor = -3.0 * model_var;
  const double e_res = std::max(floor, y.squaredNorm() - z.hph_trace - 3.0 * model_var);
  const double dn = acc.norm() - h.norm();
  const double e_norm = std::max(floor, dn * dn - model_var);
  const double d2 = disturbance_sq(s.memory, e_res, e_norm, cfg.tau_s);
  const double var = std::min(model_var + cfg.gain * cfg.gain * d2,
                              std::max(model_var, cfg.sigma_max * cfg.sigma_max));
  if (var > 2.25 * model_var) diag.raise(kFlagAccDeweighted);

  if (kalman_correct(s, diag, p, p_init, z, var, kNoInflation)) {
    ++diag.acc_samples;
  } else {
    diag.raise(kFlagAccRejected);
    ++diag.rejected_acc;
  }
}

}  // namespace eskf_detail
}  // namespace imurig::est
