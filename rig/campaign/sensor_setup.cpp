#include "rig/campaign/sensor_setup.hpp"

#include <array>
#include <cmath>
#include <cstddef>
#include <stdexcept>
#include <string>

namespace imurig::campaign {

namespace {

// Index of `value` in `table` (within a relative 1e-6, since 7.81 Hz is written as text).
template <std::size_t N>
std::size_t index_of(const std::array<double, N>& table, double value, const char* field) {
  for (std::size_t i = 0; i < N; ++i) {
    if (std::abs(table[i] - value) <= 1e-6 * table[i]) return i;
  }
  throw std::invalid_argument(std::string("sensor.") + field + " = " + std::to_string(value) +
                              " has no BNO055 register setting");
}

std::uint32_t period_us(double rate_hz, const char* field, bool zero_is_off) {
  if (zero_is_off && rate_hz == 0.0) return 0;
  if (!(rate_hz > 0.0) || !std::isfinite(rate_hz)) {
    throw std::invalid_argument(std::string("sensor.") + field + " must be a positive rate");
  }
  return static_cast<std::uint32_t>(std::llround(1e6 / rate_hz));
}

}  // namespace

fw::SensorConfig to_module_config(const seq::SensorConfig& sensor) {
  if (sensor.mode != seq::SensorMode::kAmg) {
    throw std::invalid_argument("sensor.mode: the module records raw AMG data only");
  }
  fw::SensorConfig c;
  // The tables in sequences/sensor_config.hpp are in register-code order (datasheet tables
  // 3-8, 3-10, 3-11), so an index is the code.
  c.gyr_range = static_cast<fw::bno055::GyrRange>(
      index_of(seq::kGyroRangesDps, sensor.gyro_range_dps, "gyro_range_dps"));
  c.gyr_bandwidth = static_cast<fw::GyrBandwidth>(
      index_of(seq::kGyroBandwidthsHz, sensor.gyro_bandwidth_hz, "gyro_bandwidth_hz"));
  c.acc_range = static_cast<fw::bno055::AccRange>(
      index_of(seq::kAccRangesG, sensor.acc_range_g, "acc_range_g"));
  c.acc_bandwidth = static_cast<fw::AccBandwidth>(
      index_of(seq::kAccBandwidthsHz, sensor.acc_bandwidth_hz, "acc_bandwidth_hz"));
  c.mag_rate = static_cast<fw::MagOutputRate>(
      index_of(seq::kMagOutputRatesHz, sensor.mag_output_rate_hz, "mag_output_rate_hz"));
  c.imu_period_us = period_us(sensor.imu_rate_hz, "imu_rate_hz", false);
  c.mag_period_us = period_us(sensor.mag_read_rate_hz, "mag_read_rate_hz", true);
  c.temp_period_us = period_us(sensor.temperature_rate_hz, "temperature_rate_hz", true);
  if (fw::validate(c) != fw::ConfigField::kNone) {
    throw std::invalid_argument("sensor: a rate is outside what the module accepts");
  }
  return c;
}

}  // namespace imurig::campaign
