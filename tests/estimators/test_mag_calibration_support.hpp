// Shared helpers of the magnetometer calibration tests: simulated turntable runs with hard and
// soft iron (rig/sim), and the magnetometer samples of their motion phase.
#pragma once

#include <cstdint>
#include <vector>

#include "estimators/recording.hpp"
#include "estimators/types.hpp"
#include "rig/sim/sim_profiles.hpp"
#include "rig/sim/simulated_run.hpp"
#include "rig/sim/table_profile.hpp"

namespace imurig::est::test {

/// The hard iron of the `realistic` profile (a board's offset of the paper's Fig. 4 scale).
inline const Vec3 kHardIron(12.0, -7.0, 20.0);

/// The `paper` profile (0.3 µT white noise, ideal 40 Hz reads, 1/16 µT registers) with the
/// given hard and soft iron, `record_s` long.
inline sim::SimConfig paper_config_with_iron(const Vec3& hard_iron, const Mat3& soft_iron,
                                             double record_s) {
  sim::SimConfig c = sim::make_sim_config(sim::SimProfile::kPaper);
  c.imu.mag.hard_iron_uT = hard_iron;
  c.imu.mag.soft_iron = soft_iron;
  c.record_s = record_s;
  return c;
}

/// Sensor turned over about its x axis relative to chip up: chip down, sensor z along the table
/// axis (down), so the vertical field changes sign in sensor z.
inline Quat chip_down_mounting() {
  return Quat::Identity();
}

/// Magnetometer samples in [start_ns, end_ns].
inline std::vector<Vec3> mag_between(const ImuRecording& rec, std::int64_t start_ns,
                                     std::int64_t end_ns) {
  std::vector<Vec3> out;
  for (const TriadSample& s : rec.mag) {
    if (s.t_ns >= start_ns && s.t_ns <= end_ns) out.push_back(s.v);
  }
  return out;
}

/// Magnetometer samples of the motion phase of a simulated rotation: rest `rest_s`, then
/// `revolutions` turns at `rate_dps`, then rest `rest_s` (record length fitted to the motion).
inline std::vector<Vec3> rotation_samples(sim::SimConfig config, double rate_dps,
                                          double revolutions, std::uint64_t seed,
                                          double rest_s = 2.0) {
  const sim::ProfilePhase turn =
      sim::ProfilePhase::revolutions_at(rate_dps * kDegToRad, revolutions);
  const double motion_s = sim::ScriptedProfile::phase_duration_s(turn, config.table_accel_rad_s2);
  config.record_s = 2.0 * rest_s + motion_s;
  const sim::ScriptedProfile profile(
      {sim::ProfilePhase::rest(rest_s), turn, sim::ProfilePhase::rest(rest_s)},
      config.table_accel_rad_s2);
  const sim::SimulatedRun run = sim::simulate_run(config, profile, seed);
  return mag_between(run.recording, run.motion_start_ns, run.motion_end_ns);
}

}  // namespace imurig::est::test
