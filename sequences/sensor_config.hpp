// The module's BNO055 settings for a campaign: a plain struct in the paper's units (Table 1).
// The firmware protocol has its own wire struct; the engine maps this one onto it.
#pragma once

#include <array>
#include <optional>
#include <span>
#include <string_view>

namespace imurig::seq {

/// The BNO055's non-fusion operating modes (datasheet §3.3.2, OPR_MODE): which raw sensors run.
/// The rig records raw data, so the fusion modes (IMU, NDOF, …) are not offered.
enum class SensorMode { kAmg, kAccGyro, kAccMag, kMagGyro, kAccOnly, kMagOnly, kGyroOnly };

/// Datasheet names: "AMG", "ACCGYRO", "ACCMAG", "MAGGYRO", "ACCONLY", "MAGONLY", "GYROONLY"
/// (parse_sensor_mode ignores case).
std::string_view to_string(SensorMode mode);
std::optional<SensorMode> parse_sensor_mode(std::string_view name);
std::span<const std::string_view> sensor_mode_names();
bool has_gyro(SensorMode mode);
bool has_acc(SensorMode mode);
bool has_mag(SensorMode mode);

/// Defaults are the paper's Table 1 (gyro 1/16 °/s per LSB per the datasheet; Table 1's 1/64 is
/// a misprint, see estimators/sensor_noise.hpp).
struct SensorConfig {
  double gyro_range_dps = 500.0;  // ± full scale
  double gyro_bandwidth_hz = 230.0;
  double acc_range_g = 4.0;  // ± full scale, g = 9.80665 m/s²
  double acc_bandwidth_hz = 250.0;
  double imu_rate_hz = 100.0;          // gyro and accelerometer read (and recorded) every 0.01 s
  double mag_output_rate_hz = 25.0;    // the chip's magnetometer output data rate (at most 30 Hz)
  double mag_read_rate_hz = 40.0;      // the firmware reads the magnetometer every 0.025 s
  double temperature_rate_hz = 1.0;    // chip temperature record rate (not in the paper: ours)
  SensorMode mode = SensorMode::kAmg;  // all three raw sensors, no fusion
};

// Values the BNO055 can be set to in the non-fusion modes (datasheet table 3-8, 3-11, 3-13).
inline constexpr std::array<double, 5> kGyroRangesDps{2000.0, 1000.0, 500.0, 250.0, 125.0};
inline constexpr std::array<double, 8> kGyroBandwidthsHz{523.0, 230.0, 116.0, 47.0,
                                                         23.0,  12.0,  64.0,  32.0};
inline constexpr std::array<double, 4> kAccRangesG{2.0, 4.0, 8.0, 16.0};
inline constexpr std::array<double, 8> kAccBandwidthsHz{7.81,  15.63, 31.25, 62.5,
                                                        125.0, 250.0, 500.0, 1000.0};
inline constexpr std::array<double, 8> kMagOutputRatesHz{2.0,  6.0,  8.0,  10.0,
                                                         15.0, 20.0, 25.0, 30.0};

/// Standard gravity, the unit of acc_range_g.
inline constexpr double kStandardGravity = 9.80665;

}  // namespace imurig::seq
