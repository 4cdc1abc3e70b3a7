// Why an estimator did not use a sample as given (x-io Fusion's flags, VQF's rest/rejection state).
// Estimators never throw in the hot path: every refusal is counted and flagged here.
#pragma once

#include <cstdint>

namespace imurig::est {

enum Flag : std::uint32_t {
  kFlagNone = 0,
  kFlagNonFinite = 1u << 0,           // NaN or ±inf in a sample: sample ignored
  kFlagZeroVector = 1u << 1,          // accelerometer or magnetometer norm ~0: sample ignored
  kFlagBadTimeStep = 1u << 2,         // dt ≤ 0 or non-finite: gyro step ignored
  kFlagGyroSaturated = 1u << 3,       // an axis at or beyond the range: clipped, uncertainty raised
  kFlagDegenerateVectors = 1u << 4,   // accelerometer ∥ magnetometer: no q-method attitude
  kFlagNoAccelerometer = 1u << 5,     // magnetometer arrived before any accelerometer sample
  kFlagAccDeweighted = 1u << 6,       // accelerometer trusted less (external acceleration seen)
  kFlagAccRejected = 1u << 7,         // accelerometer innovation failed the gate
  kFlagMagRejected = 1u << 8,         // magnetometer innovation failed the gate
  kFlagCovarianceRepaired = 1u << 9,  // covariance lost symmetry/positivity and was repaired
  kFlagReinitialised = 1u << 10,      // attitude re-initialised after persistent inconsistency
  kFlagAttitudeInflated = 1u << 11,   // innovation inconsistent at rest: attitude covariance raised
  kFlagImplausible = 1u << 12,        // beyond any MEMS sensor (plausibility.hpp): sample ignored
  kFlagGap = 1u << 13,                // a step longer than kMaxGapS: not propagated, re-initialised
};

struct Diagnostics {
  std::uint64_t gyr_samples = 0;  // accepted (possibly clipped) gyro steps
  std::uint64_t acc_samples = 0;  // accelerometer samples used in a correction
  std::uint64_t mag_samples = 0;  // magnetometer samples used in a correction
  std::uint64_t rejected_gyr = 0;
  std::uint64_t rejected_acc = 0;
  std::uint64_t rejected_mag = 0;
  std::uint64_t saturated_gyr = 0;
  std::uint32_t last_flags = 0;    // flags raised by the most recent update call
  std::uint32_t sticky_flags = 0;  // every flag raised since construction or reset

  void raise(std::uint32_t flags) {
    last_flags |= flags;
    sticky_flags |= flags;
  }
  bool has(std::uint32_t flag) const { return (sticky_flags & flag) != 0; }
};

}  // namespace imurig::est
