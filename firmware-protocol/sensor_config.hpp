// The BNO055 configuration the module applies and records (PROTOCOL.md §3.3): register codes of
// every range, bandwidth and output rate, plus the firmware's read periods. The magnetometer has
// two rates that must not be confused: the chip's output rate (25 Hz in the paper's Table 1) and
// the firmware's read rate (40 Hz), so a read may return a repeated sample
// (docs/module-hardware.md, "Rates"). One struct serves the configure/read-config messages and the
// recording file header. Freestanding.
#pragma once

#include <cstddef>
#include <cstdint>

#include "firmware-protocol/bno055.hpp"
#include "firmware-protocol/byte_io.hpp"

namespace imurig::fw {

/// ACC_Config bits 4:2 (datasheet Table 3-8).
enum class AccBandwidth : std::uint8_t {
  k7_81Hz = 0,
  k15_63Hz = 1,
  k31_25Hz = 2,
  k62_5Hz = 3,
  k125Hz = 4,
  k250Hz = 5,
  k500Hz = 6,
  k1000Hz = 7,
};

/// GYR_Config_0 bits 5:3 (datasheet Table 3-11).
enum class GyrBandwidth : std::uint8_t {
  k523Hz = 0,
  k230Hz = 1,
  k116Hz = 2,
  k47Hz = 3,
  k23Hz = 4,
  k12Hz = 5,
  k64Hz = 6,
  k32Hz = 7,
};

/// MAG_Config bits 2:0 (datasheet Table 3-10): the chip's output data rate.
enum class MagOutputRate : std::uint8_t {
  k2Hz = 0,
  k6Hz = 1,
  k8Hz = 2,
  k10Hz = 3,
  k15Hz = 4,
  k20Hz = 5,
  k25Hz = 6,
  k30Hz = 7,
};

/// MAG_Config bits 4:3.
enum class MagOperationMode : std::uint8_t {
  kLowPower = 0,
  kRegular = 1,
  kEnhancedRegular = 2,
  kHighAccuracy = 3,
};

/// UNIT_SEL bits the decoder understands (others must be 0).
inline constexpr std::uint8_t kUnitSelAccMg = 0x01;   // accelerometer in mg (1 LSB = 1 mg)
inline constexpr std::uint8_t kUnitSelGyrRps = 0x02;  // gyro in rad/s (900 LSB = 1 rad/s)
inline constexpr std::uint8_t kUnitSelTempF = 0x10;   // temperature in °F (2 LSB = 1 °F)
inline constexpr std::uint8_t kUnitSelKnownBits = 0x13;

/// Defaults are the paper's Table 1 in AMG mode: gyro ±500 °/s / 230 Hz, accelerometer ±4 g /
/// 250 Hz, magnetometer 25 Hz output, read every 10 ms (gyro+acc), 25 ms (mag); temperature 1 Hz.
struct SensorConfig {
  std::uint8_t opr_mode = bno055::kOprModeAmg;  // OPR_MODE; version 1 accepts only AMG
  std::uint8_t unit_sel = 0;                    // UNIT_SEL (0: m/s², °/s, °C)
  bno055::AccRange acc_range = bno055::AccRange::k4g;
  AccBandwidth acc_bandwidth = AccBandwidth::k250Hz;
  bno055::GyrRange gyr_range = bno055::GyrRange::k500;
  GyrBandwidth gyr_bandwidth = GyrBandwidth::k230Hz;
  MagOutputRate mag_rate = MagOutputRate::k25Hz;
  MagOperationMode mag_mode = MagOperationMode::kRegular;
  std::uint32_t imu_period_us = 10'000;      // gyro + accelerometer read period (100 Hz)
  std::uint32_t mag_period_us = 25'000;      // magnetometer read period (40 Hz); 0: not read
  std::uint32_t temp_period_us = 1'000'000;  // temperature read period (1 Hz); 0: not read

  bool operator==(const SensorConfig&) const = default;
};

inline constexpr std::size_t kSensorConfigWireSize = 20;

/// The first invalid field, for error details (ErrorResponse::detail) and messages.
enum class ConfigField : std::uint8_t {
  kNone = 0,
  kOprMode,
  kUnitSel,
  kAccRange,
  kAccBandwidth,
  kGyrRange,
  kGyrBandwidth,
  kMagRate,
  kMagMode,
  kImuPeriod,
  kMagPeriod,
  kTempPeriod,
};

/// Accepted periods (µs): the IMU at 1…400 Hz, the magnetometer and temperature 0 (off) or in
/// range.
inline constexpr std::uint32_t kMinImuPeriodUs = 2'500;
inline constexpr std::uint32_t kMaxImuPeriodUs = 1'000'000;
inline constexpr std::uint32_t kMinMagPeriodUs = 2'500;
inline constexpr std::uint32_t kMaxMagPeriodUs = 10'000'000;
inline constexpr std::uint32_t kMinTempPeriodUs = 100'000;
inline constexpr std::uint32_t kMaxTempPeriodUs = 60'000'000;

/// kNone if every field holds a value version 1 defines.
ConfigField validate(const SensorConfig& config);

/// Field-by-field little-endian serialisation (kSensorConfigWireSize bytes, layout in
/// PROTOCOL.md §3.3). read_sensor_config does not validate: call validate().
void write_sensor_config(ByteWriter& out, const SensorConfig& config);
SensorConfig read_sensor_config(ByteReader& in);

/// Page-1 register values to write in CONFIG mode (normal power modes).
std::uint8_t acc_config_register(const SensorConfig& config);
std::uint8_t gyr_config0_register(const SensorConfig& config);
std::uint8_t mag_config_register(const SensorConfig& config);

/// Nominal rates in millihertz (exact integers: 7.81 Hz → 7810).
std::uint32_t acc_bandwidth_mhz(AccBandwidth bw);
std::uint32_t gyr_bandwidth_mhz(GyrBandwidth bw);
std::uint32_t mag_output_rate_mhz(MagOutputRate rate);

/// SI value of register counts under `config`'s UNIT_SEL (bno055.hpp scaling), computed as
/// counts / lsb_per_unit × unit_in_si — the same operations as rig/sim, so both paths agree
/// bit for bit.
struct SiScale {
  double gyr_lsb_per_unit = 16.0;  // °/s (or rad/s with kUnitSelGyrRps)
  double gyr_unit_in_si = 0.0;     // rad/s per unit
  double acc_lsb_per_unit = 100.0;
  double acc_unit_in_si = 1.0;
  double mag_lsb_per_unit = 16.0;

  double gyr(std::int16_t counts) const {
    return static_cast<double>(counts) / gyr_lsb_per_unit * gyr_unit_in_si;
  }
  double acc(std::int16_t counts) const {
    return static_cast<double>(counts) / acc_lsb_per_unit * acc_unit_in_si;
  }
  double mag(std::int16_t counts) const { return static_cast<double>(counts) / mag_lsb_per_unit; }
};
SiScale si_scale(const SensorConfig& config);

/// Temperature register (int8) in °C under `config`'s UNIT_SEL.
double temperature_celsius(std::int8_t counts, const SensorConfig& config);

}  // namespace imurig::fw
