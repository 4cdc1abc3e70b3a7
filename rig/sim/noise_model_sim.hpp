// A noise model (estimators/noise_model.hpp) as the simulator's BNO055 error processes, so that
// identified noise closes the loop: record → `rig allan` → noise.json → `rig simulate --noise`.
//
// Mapping into TriadErrorConfig (bno055_model.hpp), per axis:
// - white_density = √(N² − LSB² Δt / 12): the model's N is the measured output's white noise,
//   register rounding included, and the simulator rounds to the register itself (a term smaller
//   than the rounding alone is set to 0 and reported);
// - bias_walk_density = K;
// - bias instability as a Gauss–Markov process with σ = B · 0.6642824703 / 0.61736 = 1.076 B and
//   correlation time T_c = τ_B / 1.8926 (its ADEV peaks at 0.61736 σ at τ = 1.8926 T_c: the
//   plateau's level at the plateau's τ), τ_B the geometric mean over the axes (the simulator has
//   one T_c per triad);
// - Q and R have no counterpart in the sensor model and are reported, not simulated.
// Only terms with status identified or given are used: an upper bound is not noise to inject.
#pragma once

#include <string>
#include <vector>

#include "estimators/noise_model.hpp"
#include "estimators/registry.hpp"
#include "rig/sim/bno055_model.hpp"

namespace imurig::sim {

/// Sets the gyro and accelerometer error processes of `imu` from `model` (other fields are
/// kept). Returns notes on what could not be represented. Throws std::invalid_argument for an
/// invalid model.
std::vector<std::string> apply_noise_model(const est::NoiseModel& model, Bno055Config& imu);

/// The same as `--sim key=value` overrides of SimConfig (bind_params keys gyro.white_density …),
/// for code paths that configure the simulator by overrides (the study of `rig simulate`). `base`
/// supplies the register period and the fields the model leaves alone; `notes` (optional)
/// receives apply_noise_model's notes.
est::ParamOverrides noise_model_overrides(const est::NoiseModel& model, const Bno055Config& base,
                                          std::vector<std::string>* notes = nullptr);

}  // namespace imurig::sim
