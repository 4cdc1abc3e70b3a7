// Initial filter state from the rest phase at the start of a recording (the two initialisation
// modes of docs/estimators.md, "Initialisation"), the q-method weights of the paper's eq. (3), and
// the magnetic reference B0 for recorded data (docs/conventions.md, "Measurements").
//
// Windows: each sensor's window is its first `window_s` seconds on its own clock,
// [t_first, t_first + window_s), since each sensor keeps its own timestamps. The recording is
// assumed to be at rest over the window (the paper: 60 s of rest, motion after ~100 s).
//
// These are setup functions: they throw std::invalid_argument (bad arguments) or
// std::runtime_error (the recording cannot support the request, e.g. an empty window), with a
// message naming the problem.
#pragma once

#include <cstddef>
#include <cstdint>

#include "estimators/recording.hpp"
#include "estimators/types.hpp"

namespace imurig::est {

enum class InitMode {
  kPaper,    // q0 = identity, bias = mean gyro over the window (the paper)
  kAligned,  // same bias, attitude from the q-method on the window's mean vectors
};

enum class InitHeading {
  kIdentity,      // kPaper: no attitude estimate at all
  kMagnetometer,  // kAligned with a magnetometer: full attitude from the q-method
  kYawZero,       // kAligned without a magnetometer: tilt from the accelerometer, yaw set to 0
};

struct InitialState {
  Quat q_wb = Quat::Identity();
  Vec3 gyro_bias_rad_s = Vec3::Zero();
  InitMode mode = InitMode::kPaper;
  InitHeading heading = InitHeading::kIdentity;
  double q_method_loss = 0.0;   // Wahba loss of the q-method solution (kMagnetometer only)
  std::size_t gyr_samples = 0;  // samples averaged in each window
  std::size_t acc_samples = 0;
  std::size_t mag_samples = 0;
};

/// Initial attitude and gyro bias. kPaper: identity and the mean gyro over the first window_s
/// seconds. kAligned: the same bias; the attitude solves Wahba's problem (Davenport q-method,
/// q_method_weights) for the mean accelerometer (reference −e3) and the mean magnetometer
/// (reference b0_world_uT/‖b0‖) over the window. Without magnetometer samples kAligned gives the
/// tilt from the accelerometer with yaw 0 (heading = kYawZero). b0_world_uT is used only by
/// kAligned with a magnetometer (in simulation the true field; on recorded data
/// reference_field_from_rest()).
InitialState initial_state(const ImuRecording& recording, InitMode mode, const Vec3& b0_world_uT,
                           double window_s = 60.0);

/// Attitude with yaw 0 whose predicted rest accelerometer −Rᵀe3 points along `acc_body`:
/// pitch = atan2(â_x, √(â_y² + â_z²)), roll = atan2(−â_y, −â_z) (NED, ZYX; chip up gives roll π).
Quat tilt_from_accelerometer(const Vec3& acc_body);

/// The magnetic reference in a magnetic-north NED frame from the rest phase: the mean field is
/// levelled with the tilt of the mean accelerometer, then B0 = [|B_h|, 0, B_v] (µT). Throws when
/// either window is empty or the horizontal field is too small to define north.
Vec3 reference_field_from_rest(const ImuRecording& recording, double window_s = 60.0);

/// q-method weights a_i = 1/σ_i² (paper eq. (3); docs/estimators.md, "q-method"). σ_i is the
/// largest per-axis standard deviation over the window of the normalised vector: accelerometer â =
/// a/|a| per sample; magnetometer the field's std divided by the mean |B|. σ is floored at the
/// register rounding noise LSB/√12 (normalised), so quantised data that happens to be constant over
/// the window does not give an infinite weight.
struct QMethodWeights {
  double acc = 0.0;  // a_acc = 1/σ_acc²
  double mag = 0.0;  // a_mag = 1/σ_mag² (0 when the recording has no magnetometer)
  double acc_sigma = 0.0;
  double mag_sigma = 0.0;
};
QMethodWeights q_method_weights(const ImuRecording& recording, double window_s = 60.0);

}  // namespace imurig::est
