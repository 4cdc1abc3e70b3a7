// One simulated recording: the turntable world sampled by the BNO055 model on the module clock,
// with the exact truth of every gyro/accelerometer sample and the analytic world for any other
// instant.
#pragma once

#include <cstdint>
#include <iosfwd>
#include <span>
#include <string>
#include <vector>

#include "estimators/recording.hpp"
#include "rig/sim/bno055_model.hpp"
#include "rig/sim/sim_profiles.hpp"
#include "rig/sim/turntable_world.hpp"

namespace imurig::sim {

/// Truth at one gyro/accelerometer sample (same index as recording.gyr and recording.acc).
struct TruthSample {
  std::int64_t t_ns = 0;            // module timestamp of the sample
  double t_world_s = 0.0;           // world time at which it was taken
  Quat q_wb = Quat::Identity();     // true attitude
  Vec3 gyro_bias_b = Vec3::Zero();  // true additive gyro bias, sensor frame, rad/s
  Vec3 acc_bias_b = Vec3::Zero();   // true additive accelerometer bias, m/s²
  Vec3 accel_w = Vec3::Zero();      // true container-frame acceleration a_W (paper Fig. 7)
  double table_angle_rad = 0.0;     // true table angle (ripple included)
  double table_rate_rad_s = 0.0;
  bool in_motion = false;  // the table is turning or accelerating at this instant
};

/// Result of simulate_run(). `world` refers to the TableAngleSource passed to simulate_run,
/// which must outlive this object for truth_at_*() to be used.
struct SimulatedRun {
  SimulatedRun(const SimConfig& cfg, const TableAngleSource& source, std::uint64_t run_seed)
      : config(cfg), seed(run_seed), world(cfg.world, source) {}

  SimConfig config;
  std::uint64_t seed;
  TurntableWorld world;  // analytic truth at any world time

  std::vector<RegisterSample> registers;  // what the firmware writes to SD, in time order
  ImuRecording recording;                 // registers decoded to SI
  std::vector<TruthSample> truth;         // one per gyro/acc sample

  // Motion of the table, world time and module ticks.
  double motion_start_s = 0.0;
  double motion_end_s = 0.0;
  std::int64_t motion_start_ns = 0;
  std::int64_t motion_end_ns = 0;

  // Per-run sensor errors as drawn from the seed.
  Mat3 gyro_error_matrix = Mat3::Identity();  // I + S + M
  Mat3 acc_error_matrix = Mat3::Identity();
  Vec3 gyro_turn_on_bias = Vec3::Zero();
  Vec3 acc_turn_on_bias = Vec3::Zero();

  /// World time of a module tick under the run's module clock.
  double world_time_s(std::int64_t module_ns) const {
    return config.imu.module_clock.world_s_at(module_ns);
  }
  WorldState truth_at_world(double t_world_s) const { return world.state(t_world_s); }
  WorldState truth_at_module(std::int64_t module_ns) const {
    return world.state(world_time_s(module_ns));
  }
};

/// Simulates config.record_s of recording (module clock, from tick 0) of the sensor on a table
/// moving as `source` says. Same config and seed → bit-identical registers.
/// Throws std::invalid_argument on an invalid config.
SimulatedRun simulate_run(const SimConfig& config, const TableAngleSource& source,
                          std::uint64_t seed);

/// Register samples as text, one per line: "t_ns,sensor,cx,cy,cz" with sensor acc|mag|gyr,
/// after a header line with those names (the golden-file format).
void write_register_csv(std::ostream& out, std::span<const RegisterSample> samples);
std::string register_csv(std::span<const RegisterSample> samples);

}  // namespace imurig::sim
