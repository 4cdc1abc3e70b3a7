#include "rig/sim/simulated_run.hpp"

#include <charconv>
#include <cmath>
#include <ostream>
#include <sstream>
#include <stdexcept>

namespace imurig::sim {
namespace {

std::int64_t module_ns_of_world(const DeviceClock& clock, double world_s) {
  return s_to_ns(clock.local_s(world_s));
}

}  // namespace

SimulatedRun simulate_run(const SimConfig& config, const TableAngleSource& source,
                          std::uint64_t seed) {
  if (!std::isfinite(config.record_s) || config.record_s <= 0.0 || config.record_s > 1e6)
    throw std::invalid_argument("SimConfig.record_s must be finite, > 0 and <= 1e6 s");

  SimulatedRun run(config, source, seed);
  Bno055Model model(config.imu, seed);
  const DeviceClock& clock = config.imu.module_clock;

  run.gyro_error_matrix = model.gyro().error_matrix();
  run.acc_error_matrix = model.acc().error_matrix();
  run.gyro_turn_on_bias = model.gyro().turn_on_bias();
  run.acc_turn_on_bias = model.acc().turn_on_bias();
  run.motion_start_s = source.motion_start_s();
  run.motion_end_s = source.motion_end_s();
  run.motion_start_ns = module_ns_of_world(clock, run.motion_start_s);
  run.motion_end_ns = module_ns_of_world(clock, run.motion_end_s);

  const std::int64_t record_ns = s_to_ns(config.record_s);
  const std::int64_t imu_period = config.imu.imu_period_ns;
  const std::int64_t mag_period = config.imu.mag.read_period_ns;
  const bool mag_on = config.imu.mag.enabled;
  const auto n_imu = static_cast<std::size_t>((record_ns + imu_period - 1) / imu_period);
  const auto n_mag_reads =
      mag_on ? static_cast<std::size_t>((record_ns + mag_period - 1) / mag_period) : 0;

  run.registers.reserve(2 * n_imu + n_mag_reads);
  run.truth.reserve(n_imu);

  const TurntableWorld& world = run.world;
  std::int64_t next_mag_ns = mag_on ? 0 : record_ns;
  auto read_mag = [&](std::int64_t read_ns) {
    const Bno055Model::MagPoll poll = model.poll_mag(read_ns);
    if (!poll.fresh) return;
    const WorldState at = world.state(poll.field_time_s);
    run.registers.push_back({read_ns, SensorKind::kMag, model.sample_mag(at.field_b_uT)});
  };

  for (std::size_t k = 0; k < n_imu; ++k) {
    const std::int64_t t_ns = static_cast<std::int64_t>(k) * imu_period;
    // Reads of the same tick follow register order: acc, mag, gyr.
    while (next_mag_ns < t_ns && next_mag_ns < record_ns) {
      read_mag(next_mag_ns);
      next_mag_ns += mag_period;
    }
    const double t_world = clock.world_s_at(t_ns);
    const WorldState w = world.state(t_world);

    TruthSample& truth = run.truth.emplace_back();
    truth.t_ns = t_ns;
    truth.t_world_s = t_world;
    truth.q_wb = w.q_wb;
    truth.gyro_bias_b = model.gyro().bias();
    truth.acc_bias_b = model.acc().bias();
    truth.accel_w = w.accel_w;
    truth.table_angle_rad = w.table.angle_rad;
    truth.table_rate_rad_s = w.table.rate_rad_s;
    truth.in_motion = w.table.rate_rad_s != 0.0 || w.table.accel_rad_s2 != 0.0;

    run.registers.push_back({t_ns, SensorKind::kAcc, model.sample_acc(w.specific_force_b)});
    if (next_mag_ns == t_ns) {
      read_mag(next_mag_ns);
      next_mag_ns += mag_period;
    }
    run.registers.push_back({t_ns, SensorKind::kGyr, model.sample_gyro(w.omega_b)});
  }
  while (next_mag_ns < record_ns) {
    read_mag(next_mag_ns);
    next_mag_ns += mag_period;
  }

  run.recording = decode_registers(run.registers);
  return run;
}

void write_register_csv(std::ostream& out, std::span<const RegisterSample> samples) {
  out << "t_ns,sensor,cx,cy,cz\n";
  char buf[96];
  for (const RegisterSample& s : samples) {
    char* p = buf;
    char* const end = buf + sizeof buf;
    p = std::to_chars(p, end, s.t_ns).ptr;
    *p++ = ',';
    const std::string_view name = to_string(s.sensor);
    for (char ch : name) *p++ = ch;
    for (std::int16_t c : s.counts) {
      *p++ = ',';
      p = std::to_chars(p, end, c).ptr;
    }
    *p++ = '\n';
    out.write(buf, p - buf);
  }
}

std::string register_csv(std::span<const RegisterSample> samples) {
  std::ostringstream out;
  write_register_csv(out, samples);
  return out.str();
}

}  // namespace imurig::sim
