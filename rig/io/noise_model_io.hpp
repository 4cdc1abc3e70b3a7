// Noise-model files: the Kalibr IMU noise YAML (imu.yaml, read by Kalibr and most VIO toolkits)
// and the project's JSON form with every term.
//
// Kalibr (yaml-cpp): keys accelerometer_noise_density [m/s²/√Hz], accelerometer_random_walk
// [m/s³/√Hz], gyroscope_noise_density [rad/s/√Hz], gyroscope_random_walk [rad/s²/√Hz],
// update_rate [Hz], rostopic. noise_density is the white-noise density N and random_walk the
// rate random walk K of the Allan analysis: densities, not per-sample σ (σ_d = N √rate, σ_bd =
// K / √rate). The format has one value per sensor: the largest axis is written (the filters'
// conservative choice), and reading sets all three axes to it. It has no field for Q, B or R.
//
// JSON (nlohmann_json):
//   {"format": "imurig-noise-model", "version": 1, "update_rate_hz": 100,
//    "gyro": {"x": {"random_walk": {"status": "identified",
//                                   "si": {"value": …, "lower": …, "upper": …,
//                                          "unit": "rad/s/sqrt(Hz)"},
//                                   "ieee952": {"value": …, "lower": …, "upper": …,
//                                               "unit": "deg/sqrt(h)"},
//                                   "window_s": [0.1, 20]},
//                    … every term …, "bias_instability_tau_s": null},
//             "y": …, "z": …},
//    "acc": …}
// Unknown values are null. Reading takes the SI values (the conventional ones are derived) and
// checks that every term of every axis is present.
//
// Every error names the file, and for YAML the line, e.g. "imu.yaml:4: gyroscope_noise_density:
// 'abc' is not a number".
#pragma once

#include <filesystem>
#include <string>
#include <string_view>

#include "estimators/noise_model.hpp"

namespace imurig::io {

std::string format_kalibr_yaml(const est::NoiseModel& model, std::string_view rostopic = "/imu0");
void write_kalibr_yaml(const std::filesystem::path& path, const est::NoiseModel& model,
                       std::string_view rostopic = "/imu0");
/// Throws std::runtime_error naming `source` (and the line) for a parse error, a missing key, a
/// value that is not a finite number ≥ 0, or an update_rate that is not > 0.
est::NoiseModel parse_kalibr_yaml(std::string_view text, std::string_view source);
est::NoiseModel read_kalibr_yaml(const std::filesystem::path& path);

std::string format_noise_json(const est::NoiseModel& model);
void write_noise_json(const std::filesystem::path& path, const est::NoiseModel& model);
/// Throws std::runtime_error naming `source` and the JSON path of the field at fault.
est::NoiseModel parse_noise_json(std::string_view text, std::string_view source);
est::NoiseModel read_noise_json(const std::filesystem::path& path);

/// Kalibr YAML or JSON, by extension (.yaml/.yml, .json), else by content (JSON starts with '{').
est::NoiseModel read_noise_model(const std::filesystem::path& path);

}  // namespace imurig::io
