// A static record for the Allan analysis (the paper's 7 h run at rest): the sensor at rest on the
// table, sampled by the same BNO055 model as simulate_run, without the per-sample truth and the
// register buffer a full run keeps, so 7 h at 100 Hz take a fraction of a second.
//
// Same config and seed → the same recording as simulate_run with a profile that only rests
// (each sensor has its own noise streams, so interleaving does not matter; tested).
#pragma once

#include <cstdint>

#include "estimators/recording.hpp"
#include "rig/sim/sim_profiles.hpp"

namespace imurig::sim {

/// duration_s of recording (module clock, from tick 0) of the sensor at rest with the config's
/// mounting, tilt and field (config.record_s is not used). The magnetometer is recorded when
/// config.imu.mag.enabled. Throws std::invalid_argument for a duration that is not finite, > 0
/// and ≤ 1e6 s, or an invalid config.
ImuRecording simulate_static_record(const SimConfig& config, double duration_s, std::uint64_t seed);

}  // namespace imurig::sim
