// Register-level model of the Bosch BNO055 in AMG mode as the module firmware reads it
// (docs/simulation.md, "The sensor model"; datasheet rev 1.4; docs/module-hardware.md, "BNO055").
// Output is what the firmware writes to SD: int16 register counts stamped with int64 ns module
// ticks. Temperature drift is not modelled, nor the gyro/accelerometer low-pass bandwidth
// (230/250 Hz, far above the table's motion).
//
// Measurement of a gyro/accelerometer triad, per sample k (Δt = IMU period on the module clock):
//   y[k] = (I + S + M) x_true + b_on + b_rw[k] + b_gm[k] + n[k],
//   n ~ N(0, N²/Δt), b_rw[k+1] = b_rw[k] + K √Δt w, b_gm[k+1] = φ b_gm[k] + σ √(1−φ²) w,
//   φ = exp(−Δt/τ); then saturated at range and rounded to the register LSB (fw::to_counts).
// Magnetometer: m = A_soft B_B + b_hard + n, n ~ N(0, σ²) per chip sample.
//
// Random streams: each source has its own NormalGenerator seeded derive_seed(run_seed, id), so
// the same seed gives identical samples and enabling a source never shifts another's stream.
// Stream ids (stable, part of the recording's reproducibility contract):
//   gyro  101 white, 102 bias random walk, 103 bias instability, 104 turn-on bias draw,
//         105 scale/misalignment draw
//   acc   201 … 205 in the same order
//   mag   301 white
#pragma once

#include <array>
#include <cstdint>
#include <span>
#include <string_view>
#include <type_traits>

#include "estimators/recording.hpp"
#include "estimators/types.hpp"
#include "rig/sim/normal.hpp"

namespace imurig::sim {

/// Which data register block a sample came from; values follow the register order
/// (ACC 0x08, MAG 0x0E, GYR 0x14), which is also the order of samples sharing one tick.
enum class SensorKind : std::uint16_t { kAcc = 0, kMag = 1, kGyr = 2 };

std::string_view to_string(SensorKind kind);

/// One register read as the firmware stores it. 16 bytes without padding, so buffers of samples
/// compare with memcmp.
struct RegisterSample {
  std::int64_t t_ns = 0;  // module ticks, ns
  SensorKind sensor = SensorKind::kAcc;
  std::array<std::int16_t, 3> counts{};

  bool operator==(const RegisterSample&) const = default;
};
static_assert(sizeof(RegisterSample) == 16);
static_assert(std::has_unique_object_representations_v<RegisterSample>);

/// Register scaling, counts per SI unit (UNIT_SEL default; firmware-protocol/bno055.hpp).
double counts_per_si(SensorKind kind);

/// A device clock: local time runs fast by ppm·1e-6 against world time, and local time 0 is
/// world time offset_s: world = local / (1 + ppm·1e-6) + offset.
struct DeviceClock {
  double ppm = 0.0;
  double offset_s = 0.0;

  double world_s(double local_s) const { return local_s / (1.0 + ppm * 1e-6) + offset_s; }
  double local_s(double world_s) const { return (world_s - offset_s) * (1.0 + ppm * 1e-6); }
  double world_s_at(std::int64_t local_ns) const { return world_s(ns_to_s(local_ns)); }
};

/// Error model of one gyro or accelerometer triad; SI units (rad/s or m/s²) throughout.
struct TriadErrorConfig {
  Vec3 white_density = Vec3::Zero();           // N, unit/√Hz: per-sample σ = N/√Δt
  Vec3 bias_walk_density = Vec3::Zero();       // K, unit/s/√Hz: per-sample step σ = K·√Δt
  Vec3 bias_instability_sigma = Vec3::Zero();  // Gauss–Markov steady-state σ, unit
  double bias_instability_tau_s = 100.0;       // Gauss–Markov correlation time
  Vec3 turn_on_bias = Vec3::Zero();            // fixed part of the turn-on bias
  Vec3 turn_on_bias_sigma = Vec3::Zero();      // per-run drawn part, σ per axis
  Mat3 scale_misalignment = Mat3::Zero();      // fixed S + M (added to I)
  Vec3 scale_factor_sigma = Vec3::Zero();      // per-run drawn diagonal of S, fraction
  double misalignment_sigma = 0.0;             // per-run drawn off-diagonal of M, rad
  Vec3 range = Vec3::Zero();                   // saturation, ±unit per axis
};

/// Magnetometer timing: kIdeal reads a fresh sample at every 40 Hz read (the paper's model);
/// kChipClock runs the chip at its own output rate on its own clock, and a read that returns an
/// unchanged sample is not recorded (changed samples are stamped at the read tick).
enum class MagTiming { kIdeal, kChipClock };

struct MagnetometerConfig {
  bool enabled = true;
  MagTiming timing = MagTiming::kIdeal;
  double white_sigma_uT = 0.3;                   // per-sample σ (our assumption; not in paper)
  Vec3 hard_iron_uT = Vec3::Zero();              // offset b_hard
  Mat3 soft_iron = Mat3::Identity();             // A_soft
  Vec3 range_uT = Vec3(1300.0, 1300.0, 2500.0);  // datasheet; int16 caps z at 2047.9 µT
  std::int64_t read_period_ns = 25'000'000;      // firmware read, 40 Hz (module clock)
  double output_rate_hz = 25.0;                  // chip ODR (kChipClock; MAG_Config 25 Hz)
  double delay_s = 0.0;                          // a sample reflects the field at t − delay
  DeviceClock chip_clock;                        // chip time 0 = its first sample
};

/// The `paper` triads: Tables 2–3 as read in docs (paper_noise()), no turn-on bias, no scale
/// errors, ±500 °/s and ±4 g.
TriadErrorConfig paper_gyro_errors();
TriadErrorConfig paper_acc_errors();

/// Defaults are the `paper` sensor.
struct Bno055Config {
  TriadErrorConfig gyro = paper_gyro_errors();
  TriadErrorConfig acc = paper_acc_errors();
  MagnetometerConfig mag;
  std::int64_t imu_period_ns = 10'000'000;  // gyro and accelerometer, 100 Hz (module clock)
  DeviceClock module_clock;                 // timestamps are module ticks

  /// Throws std::invalid_argument naming the field at fault.
  void validate() const;
};

namespace stream {
inline constexpr std::uint64_t kGyroBase = 100;
inline constexpr std::uint64_t kAccBase = 200;
inline constexpr std::uint64_t kMagBase = 300;
inline constexpr std::uint64_t kWhite = 1;
inline constexpr std::uint64_t kBiasWalk = 2;
inline constexpr std::uint64_t kBiasInstability = 3;
inline constexpr std::uint64_t kTurnOnBias = 4;
inline constexpr std::uint64_t kScaleMisalignment = 5;
}  // namespace stream

/// The stochastic error processes of one triad and its register conversion.
class TriadSensor {
 public:
  TriadSensor(const TriadErrorConfig& config, double period_s, double counts_per_si,
              std::uint64_t run_seed, std::uint64_t stream_base);

  /// Measures `truth` with the current bias, rounds to counts, then advances the bias processes
  /// by one period. Never throws, never allocates.
  std::array<std::int16_t, 3> sample(const Vec3& truth);

  /// Total additive bias that the next sample() applies.
  Vec3 bias() const { return turn_on_bias_ + walk_ + markov_; }
  const Vec3& turn_on_bias() const { return turn_on_bias_; }
  const Mat3& error_matrix() const { return error_matrix_; }  // I + S + M as drawn

 private:
  Vec3 normal3(NormalGenerator& g) {
    const double x = g.standard_normal();
    const double y = g.standard_normal();
    const double z = g.standard_normal();
    return Vec3(x, y, z);
  }

  Mat3 error_matrix_;
  Vec3 turn_on_bias_;
  Vec3 white_sigma_;
  Vec3 walk_step_;
  Vec3 markov_drive_;
  double markov_phi_;
  Vec3 walk_ = Vec3::Zero();
  Vec3 markov_ = Vec3::Zero();
  Vec3 limit_counts_;
  double counts_per_si_;
  bool has_white_, has_walk_, has_markov_;
  NormalGenerator white_gen_, walk_gen_, markov_gen_;
};

class Bno055Model {
 public:
  /// Validates the config and draws the per-run errors (turn-on biases, scale, misalignment).
  Bno055Model(const Bno055Config& config, std::uint64_t run_seed);

  std::array<std::int16_t, 3> sample_gyro(const Vec3& omega_b) { return gyro_.sample(omega_b); }
  std::array<std::int16_t, 3> sample_acc(const Vec3& f_b) { return acc_.sample(f_b); }

  /// Result of a firmware magnetometer read at a module tick: whether it returns a new sample,
  /// and the world time whose field that sample reflects.
  struct MagPoll {
    bool fresh = false;
    double field_time_s = 0.0;
  };
  MagPoll poll_mag(std::int64_t read_module_ns);

  /// Counts of a new magnetometer sample of the true sensor-frame field.
  std::array<std::int16_t, 3> sample_mag(const Vec3& field_b_uT);

  const TriadSensor& gyro() const { return gyro_; }
  const TriadSensor& acc() const { return acc_; }
  const Bno055Config& config() const { return config_; }

 private:
  Bno055Config config_;
  TriadSensor gyro_;
  TriadSensor acc_;
  NormalGenerator mag_white_gen_;
  Vec3 mag_limit_counts_;
  std::int64_t last_mag_index_ = -1;
};

/// Register counts → SI recording (rad/s, m/s², µT) through the register scaling. Timestamps
/// are kept (module ticks); order is preserved per sensor.
ImuRecording decode_registers(std::span<const RegisterSample> samples);

}  // namespace imurig::sim
