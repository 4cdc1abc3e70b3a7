// `rcf`: a robust complementary filter for arbitrary hand-held or tumbling motion, after the
// structure of VQF (D. Laidig, T. Seel, "VQF: Highly accurate IMU orientation estimation with
// bias estimation and magnetic disturbance rejection", Information Fusion 91, 2023), written for
// this project's interface (NED, specific force, per-sensor update calls with the step length).
//
// The attitude is the product of three parts, q_wb = q_z(δ) ⊗ q_a ⊗ q_g:
// - q_g, strapdown: q_g ← q_g ⊗ Exp((ω − b) dt), frame I "almost inertial";
// - q_a, inclination: the accelerometer is rotated into I and low-passed there (second-order
//   Butterworth, time constant tau_acc). Gravity is constant in I while the body accelerates back
//   and forth, so the low pass averages out the motion's acceleration without lagging the
//   rotation (Laidig & Seel 2023, Sec. 3.2). q_a is corrected each accelerometer sample by the
//   shortest rotation taking the low-passed direction onto "up";
// - δ, heading about the world vertical: the magnetometer is used for heading only, in the
//   frame q_a ⊗ q_g, δ following the field's heading with a first-order gain (tau_mag), so a
//   magnetometer error never tilts the attitude.
// Gyro bias b: a three-state Kalman filter (Laidig & Seel 2023, Sec. 3.3): at rest (gyro and
// accelerometer within rest thresholds of their 0.5 s low passes for rest_min_time) the measure-
// ment is the low-passed gyro; in motion the accelerometer correction rate is the measurement of
// the horizontal bias in the low-passed world frame. Disturbed magnetic field (norm or dip off the
// learnt reference) suspends the heading update for up to mag_max_rejection (Sec. 3.4).
// Additions: a magnet fixed to the sensor is a constant body-frame offset of the field; it is
// estimated online by a gated sphere fit (hard_iron_tracker.hpp) and removed before the heading
// and disturbance logic, so such a magnet is a calibration, not a disturbance.
// Changes of this implementation: every low pass takes its coefficients from the step it is
// given (the replay driver's time steps, not a fixed sample period); an accelerometer sample whose
// norm is far from g or that arrives at high rate of turn is still filtered (the low pass handles
// it) — the gating is in the low pass's time constant.
//
// Update calls never throw or allocate; refused samples are counted and flagged (diagnostics).
#pragma once

#include <array>
#include <string_view>

#include "estimators/diagnostics.hpp"
#include "estimators/estimator.hpp"
#include "estimators/hard_iron_tracker.hpp"
#include "estimators/param_binder.hpp"
#include "estimators/sensor_noise.hpp"
#include "estimators/types.hpp"

namespace imurig::est {

struct RcfParams {
  Vec3 b0_world_uT = Vec3(5.0, 8.0, 18.5);   // reference field, NED µT: its heading is "north"
  double tau_acc_s = 3.0;                    // accelerometer low pass in the frame I, s
  double tau_mag_s = 9.0;                    // heading correction time constant, s
  double gyro_range_rad_s = kGyroRangeRadS;  // |ω_i| at or beyond this is clipped and flagged
  double max_dt_s = 1.0;                     // longer gyro steps are refused
  // Rest detection.
  double rest_tau_s = 0.5;                     // low pass of gyro and accelerometer
  double rest_gyr_th_rad_s = 2.0 * kDegToRad;  // |ω − lp(ω)| below this
  double rest_acc_th_mps2 = 0.5;               // |a − lp(a)| below this
  double rest_min_s = 1.5;                     // for this long: at rest
  // Gyro-bias Kalman filter (σ in rad/s).
  double bias_sigma_init = 0.5 * kDegToRad;
  double bias_forgetting_s = 100.0;  // time for the bias σ to grow back by 0.1 °/s
  double bias_clip_rad_s = 2.0 * kDegToRad;
  double bias_sigma_motion = 0.1 * kDegToRad;
  double bias_vertical_forgetting = 1e-4;  // vertical bias in motion: this × the horizontal weight
  double bias_sigma_rest = 0.03 * kDegToRad;
  // Magnetic disturbance detection and rejection.
  double mag_current_tau_s = 0.05;  // low pass of the field's norm and dip
  double mag_ref_tau_s = 20.0;      // reference norm and dip follow undisturbed field
  double mag_norm_th = 0.1;         // |‖m‖ − ref| < this × ref
  double mag_dip_th_rad = 10.0 * kDegToRad;
  double mag_new_s = 20.0;       // a new steady field (while turning) becomes the reference
  double mag_new_first_s = 5.0;  // the same for the first reference
  double mag_new_min_gyr_rad_s = 20.0 * kDegToRad;
  double mag_min_undisturbed_s = 0.5;
  double mag_max_rejection_s = 60.0;
  double mag_rejection_factor = 2.0;
  // Online hard iron (a magnet fixed to the sensor, hard_iron_tracker.hpp); 0 disables.
  double hard_iron_online = 1.0;
  HardIronTrackerParams hard_iron;

  /// Throws std::invalid_argument naming the field.
  void validate() const;
};

/// Binds every field to a `--param` key (the field name without its unit suffix).
void bind_params(RcfParams& params, ParamBinder& binder);

/// Second-order Butterworth low pass (direct form II transposed) of an N-vector, coefficients
/// from the step's length; the first tau seconds output the running mean (no start-up transient,
/// Laidig & Seel 2023, Sec. 3.1).
template <int N>
struct LowPass {
  using Vec = Eigen::Matrix<double, N, 1>;
  Vec y = Vec::Zero();
  Vec s0 = Vec::Zero();
  Vec s1 = Vec::Zero();
  Vec sum = Vec::Zero();
  double init_time_s = 0.0;
  std::size_t init_count = 0;
  bool running = false;

  void clear() { *this = LowPass{}; }
};

/// Cached Butterworth coefficients for one (tau, dt).
struct LowPassCoefficients {
  double tau_s = -1.0;
  double dt_s = -1.0;
  double b0 = 0.0, b1 = 0.0, b2 = 0.0, a1 = 0.0, a2 = 0.0;
  void update(double tau_s, double dt_s);
};

struct RcfState {
  Quat q_gyr = Quat::Identity();  // body → I
  Quat q_acc = Quat::Identity();  // I → E6 (inclination corrected)
  double delta_rad = 0.0;         // heading of E6 → world
  Vec3 bias = Vec3::Zero();       // rad/s
  Mat3 bias_p = Mat3::Zero();     // bias covariance, (0.01 °/s)² units
  double acc_dt_s = 0.0;          // integrated time since the last accelerometer sample
  double mag_dt_s = 0.0;          // and since the last magnetometer sample
  double last_gyr_dt_s = 0.0;
  Vec3 last_gyr = Vec3::Zero();
  LowPass<3> rest_gyr_lp, rest_acc_lp, acc_lp;
  LowPass<9> motion_r_lp;
  LowPass<2> motion_bias_lp, mag_norm_dip_lp;
  double rest_gyr_dev2 = 0.0;
  double rest_s = 0.0;
  bool rest = false;
  // Magnetometer disturbance.
  double mag_ref_norm = 0.0, mag_ref_dip = 0.0;
  double mag_cand_norm = -1.0, mag_cand_dip = 0.0, mag_cand_s = 0.0;
  double mag_undisturbed_s = 0.0, mag_reject_s = 0.0;
  bool mag_disturbed = true;
  double k_mag_init = 1.0;
  HardIronTracker hard_iron;
};

class Rcf final : public AttitudeEstimator {
 public:
  explicit Rcf(const RcfParams& params = {});

  std::string_view name() const noexcept override { return "rcf"; }
  void update_gyr(const Vec3& gyr_rad_s, double dt_s) noexcept override;
  void update_acc(const Vec3& acc_mps2) noexcept override;
  void update_mag(const Vec3& mag_uT) noexcept override;
  Quat attitude() const noexcept override;
  Vec3 gyro_bias() const noexcept override { return state_.bias; }
  void reset(const Quat& q_wb, const Vec3& gyro_bias_rad_s) noexcept override;
  const Diagnostics& diagnostics() const noexcept override { return diag_; }
  std::optional<Mat3> gyro_bias_covariance() const noexcept override;

  const RcfState& state() const noexcept { return state_; }
  bool at_rest() const noexcept { return state_.rest; }
  bool mag_disturbed() const noexcept { return state_.mag_disturbed; }
  /// The hard-iron offset removed from the magnetometer, µT (zero until the fit is trusted).
  const Vec3& hard_iron_offset() const noexcept { return state_.hard_iron.offset(); }

 private:
  void detect_rest_acc(const Vec3& acc, double dt) noexcept;
  void correct_inclination(const Vec3& acc, double dt) noexcept;
  void update_bias(const Vec3& up_e6, double dt) noexcept;
  void detect_mag_disturbance(const Vec3& mag_e6, double dt) noexcept;
  double heading_gain(double dt) noexcept;

  RcfParams params_;
  double b0_heading_rad_;
  // Bias Kalman filter constants, (0.01 °/s)² units, per second where they scale with time.
  double bias_p0_;
  double bias_v_per_s_;
  double motion_p_, rest_p_;
  LowPassCoefficients c_rest_gyr_, c_rest_acc_, c_acc_, c_mag_;
  RcfState state_;
  Diagnostics diag_;
};

}  // namespace imurig::est
