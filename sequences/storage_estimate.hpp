// Expected samples per sensor and the recording's size on the module's storage, for the
// validator's storage check and the plan's summary.
//
// The bytes are an estimate until firmware-protocol fixes the recording format: per record a
// 4-byte timestamp (module µs ticks), a 2-byte header (type and sequence) and the payload, and
// per 512-byte storage block 16 bytes of header and CRC:
//   gyro + accelerometer: (4 + 2 + 12) B at imu_rate_hz (100 Hz)      = 1800 B/s
//   magnetometer:         (4 + 2 + 6) B at the recorded mag rate (25 Hz) =  300 B/s
//   temperature:          (4 + 2 + 1) B at temperature_rate_hz (1 Hz)   =    7 B/s
//   × 512 / 496 block overhead                                        ≈ 2175 B/s
// i.e. ≈ 1.3 MB per 10-minute run and ≈ 55 MB for the 7-hour static record. A caller that
// knows better (the module's reported format) passes ModuleBudget::bytes_per_s.
#pragma once

#include <cstdint>
#include <optional>

#include "sequences/sensor_config.hpp"

namespace imurig::seq {

struct RecordSizes {
  double imu_record_bytes = 4.0 + 2.0 + 12.0;         // gyro and accelerometer triads, int16 each
  double mag_record_bytes = 4.0 + 2.0 + 6.0;          // magnetometer triad
  double temperature_record_bytes = 4.0 + 2.0 + 1.0;  // int8 °C
  double block_bytes = 512.0;                         // SD card block
  double block_overhead_bytes = 16.0;                 // per block: header and CRC
};

struct SampleCounts {
  std::uint64_t gyro = 0;
  std::uint64_t acc = 0;
  std::uint64_t mag = 0;
  std::uint64_t temperature = 0;

  SampleCounts& operator+=(const SampleCounts& o);
  friend bool operator==(const SampleCounts&, const SampleCounts&) = default;
};

/// The magnetometer's recorded rate: only changed samples are recorded (docs/module-hardware.md,
/// "Rates"), so it is the slower of the chip's output rate and the firmware's read rate (25 Hz for
/// Table 1).
double recorded_mag_rate_hz(const SensorConfig& sensor);

/// Samples each sensor records in `record_s`: ⌊record_s · rate⌋, zero for a sensor the mode
/// switches off.
SampleCounts expected_samples(const SensorConfig& sensor, double record_s);

double recording_bytes_per_s(const SensorConfig& sensor, const RecordSizes& sizes = {});

/// What the module has to store: the free space and the recording's data rate. The rate is
/// estimated from `sizes` and the sensor configuration unless bytes_per_s is given.
struct ModuleBudget {
  std::uint64_t free_bytes = 0;
  std::optional<double> bytes_per_s;
  RecordSizes sizes;

  double rate_for(const SensorConfig& sensor) const {
    return bytes_per_s ? *bytes_per_s : recording_bytes_per_s(sensor, sizes);
  }
};

}  // namespace imurig::seq
