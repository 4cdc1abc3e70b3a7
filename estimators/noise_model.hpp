// The identified noise of an IMU as a value type: the five IEEE 952 terms per axis of the gyro
// and the accelerometer (allan_identification.hpp), with their intervals, and the conversions
// into the filters' noise parameters. (Conversion into the simulator's sensor model is in
// rig/sim/noise_model_sim.hpp; files in rig/io/noise_model_io.hpp.)
//
// Units: SI inside (gyro rate in rad/s, accelerometer in m/s²; see allan_identification.hpp for
// each term's unit). conventional_unit() gives the IEEE 952 units used in reports.
//
// The N of a model identified from recorded data is the white noise of the OUTPUT, register
// rounding included (rounding a rate sample to the LSB adds LSB²Δt/12 to N², sensor_noise.hpp);
// that is what the filters need, so the conversions below use it as it is.
#pragma once

#include <array>
#include <limits>
#include <string_view>

#include "estimators/allan_identification.hpp"
#include "estimators/eskf_common.hpp"
#include "estimators/mahony.hpp"
#include "estimators/types.hpp"

namespace imurig::est {

enum class ImuTriad { kGyro, kAcc };

/// "gyro" / "acc".
std::string_view to_string(ImuTriad triad);

struct TermValue {
  double value = 0.0;  // coefficient in SI (for kUpperBound: the bound)
  double lower = std::numeric_limits<double>::quiet_NaN();  // interval; NaN when unknown
  double upper = std::numeric_limits<double>::quiet_NaN();
  TermStatus status = TermStatus::kGiven;
  double window_lower_s = std::numeric_limits<double>::quiet_NaN();  // fit window, if any
  double window_upper_s = std::numeric_limits<double>::quiet_NaN();
};

struct AxisNoise {
  std::array<TermValue, kNoiseTermCount> terms;
  /// τ of the bias-instability plateau (geometric centre of its window), s; NaN when unknown.
  double bias_instability_tau_s = std::numeric_limits<double>::quiet_NaN();

  TermValue& operator[](NoiseTerm t) { return terms[term_index(t)]; }
  const TermValue& operator[](NoiseTerm t) const { return terms[term_index(t)]; }
  double value(NoiseTerm t) const { return terms[term_index(t)].value; }
};

struct TriadNoise {
  std::array<AxisNoise, 3> axes;

  /// The term's value per axis.
  Vec3 values(NoiseTerm t) const;
  /// The term's value on every axis, status kGiven, no interval.
  void set_all(NoiseTerm t, double value);
  /// The term's values per axis, status kGiven, no interval.
  void set(NoiseTerm t, const Vec3& values);
};

struct NoiseModel {
  double update_rate_hz = 100.0;  // sample rate of gyro and accelerometer
  TriadNoise gyro;                // rad/s
  TriadNoise acc;                 // m/s²

  const TriadNoise& triad(ImuTriad t) const { return t == ImuTriad::kGyro ? gyro : acc; }
  TriadNoise& triad(ImuTriad t) { return t == ImuTriad::kGyro ? gyro : acc; }

  /// Throws std::invalid_argument naming the field: a rate that is not finite and > 0, a value
  /// that is not finite or negative, an interval that is not NaN and does not bracket the value.
  void validate() const;
};

/// The terms of one axis from its identification (status, value, interval and window).
AxisNoise axis_noise(const NoiseIdentification& identification);

/// The `paper` profile's noise (sensor_noise.hpp; the reading of the paper's Tables 2–3 in
/// docs/conventions.md): gyro N, K and accelerometer N; every other term zero. Status kGiven. The
/// values are the sensor's densities WITHOUT register rounding (the simulator adds it).
NoiseModel paper_noise_model();

/// The filters' share of a model, at the model's update rate Δt = 1/update_rate_hz.
struct FilterNoise {
  Vec3 gyro_noise = Vec3::Zero();      // N per axis, rad/s/√Hz (eskf gyro_noise)
  Vec3 gyro_bias_walk = Vec3::Zero();  // per axis, rad/s²/√Hz (eskf gyro_bias_walk)
  double acc_sigma = 0.0;              // per-sample σ, m/s², largest axis (eskf/mahony acc_sigma)
};

/// - gyro_noise = N. Quantization is left out: its angle error is bounded by Q and does not
///   accumulate, while the filter would treat any white density as an angle random walk.
/// - gyro_bias_walk² = K² + 3 (2 ln2/π) B² / τ_B: the bias instability enters as the random walk
///   whose Allan variance reaches B's plateau at τ_B (K_B² τ_B / 3 = (2 ln2/π) B²), when B is
///   identified with a known τ_B. For an upper-bound K the bound is used (conservative).
/// - acc_sigma² = max over axes of N²/Δt + 2Q²/Δt² (white noise plus the per-sample scatter of
///   velocity quantization; the filters see single samples).
FilterNoise filter_noise(const NoiseModel& model);

/// Sets gyro_noise, gyro_bias_walk and acc_sigma of an ESKF from filter_noise(model).
void apply_noise_model(const NoiseModel& model, EskfBaseParams& params);
/// Sets acc_sigma_mps2 of a Mahony filter (its q-method weight) from filter_noise(model).
void apply_noise_model(const NoiseModel& model, MahonyParams& params);

/// IEEE 952 conventional unit of a term: value_conventional = value_si · factor.
struct ConventionalUnit {
  double factor = 1.0;
  std::string_view unit;
};
/// Gyro: Q deg, N deg/sqrt(h), B deg/h, K deg/h/sqrt(h), R deg/h^2. Accelerometer: Q m/s,
/// N m/s/sqrt(h), B mg, K mg/sqrt(h), R mg/h (g = 9.80665 m/s²).
ConventionalUnit conventional_unit(ImuTriad triad, NoiseTerm term);
/// SI unit text: gyro rad, rad/s/sqrt(Hz), rad/s, rad/s^2/sqrt(Hz), rad/s^2; accelerometer m/s,
/// m/s^2/sqrt(Hz), m/s^2, m/s^3/sqrt(Hz), m/s^3.
std::string_view si_unit(ImuTriad triad, NoiseTerm term);

}  // namespace imurig::est
