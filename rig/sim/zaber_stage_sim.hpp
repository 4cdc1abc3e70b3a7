// A simulated Zaber rotary stage: the device side of the Zaber ASCII grammar over a ByteStream
// (docs/turntable.md, "The simulated stage"), so the real driver is tested exactly as it runs in
// the lab (docs/architecture.md, "Devices").
//
// Model. One axis; integer microstep counter; trapezoidal velocity profiles under the `accel`
// setting, positioned moves at the `maxspeed` setting, `move vel` ramps to its rate and holds it,
// `stop` decelerates (BUSY until rest, on an integer microstep), `estop` stops at once. BUSY while
// any motion runs. Warnings: WR from power-up until a home completes; NI when a motion is
// interrupted; FS (stall), FQ latched until `warnings clear`; FD and WT while overheated, WV while
// the supply is out of range (they clear when the condition ends, not by `warnings clear`).
// While FS, FQ or FD is active every motion command is rejected (RJ … STATUSBUSY, the
// simulator's choice of reason) and the axis stays stopped; stop and estop are always accepted.
//
// The motion is the world's truth: the stage implements sim::TableAngleSource (angle = world
// microsteps × degrees_per_microstep), so a simulated IMU on the same clock senses exactly the
// motion the driver commanded — one clock, one world.
//
// The simulator is a pure handler on the EventLoop: it never blocks and never sleeps, so it runs
// in-process on virtual time or, in a separate process, on a pty's ByteStream on scaled time.
#pragma once

#include <cstdint>
#include <memory>
#include <optional>
#include <string>
#include <vector>

#include "rig/sim/table_profile.hpp"
#include "rig/sim/zaber/stage_trajectory.hpp"
#include "rig/transport/byte_stream.hpp"

namespace imurig::sim {

struct FaultWindow {
  double start_s = 0.0;  // RigClock seconds since start
  double duration_s = 0.0;
};

struct ZaberFaultConfig {
  std::optional<double> stall_at_s;        // stall at this instant if the axis moves then
  std::optional<double> stall_at_deg;      // stall when the counter passes this angle while moving
  std::optional<FaultWindow> overheat;     // FD + WT; the driver is disabled: the axis halts
  std::optional<FaultWindow> low_voltage;  // WV; the axis keeps running (a warning)
  double low_voltage_v = 9.5;
  double drop_reply_rate = 0.0;    // probability per reply of never sending it
  double bad_checksum_rate = 0.0;  // probability per checksummed message of a wrong :CC
  std::uint64_t seed = 1;
};

// Data units as on the wire: velocity V = microsteps/s × 1.6384, acceleration
// A = microsteps/s² × 1.6384 / 10000 (docs/turntable.md, "Units").
struct ZaberStageConfig {
  int device_address = 1;
  double degrees_per_microstep = 0.000234375;  // X-RSW60-class rotary stage
  std::int64_t microsteps_per_revolution = 1536000;
  std::int64_t maxspeed = 2516582;        // power-up maxspeed: 360 °/s
  std::int64_t maxspeed_limit = 5033164;  // highest maxspeed / move vel accepted: 720 °/s
  std::int64_t accel = 126;               // power-up accel: 180.2 °/s²
  std::int64_t accel_limit = 3775;        // highest accel accepted (≈ 5400 °/s²); 0 runs at it
  int resolution = 64;                    // microsteps per step (`get resolution`)
  std::int64_t power_up_microsteps = 0;   // world position of the table at power-up
  std::int64_t home_sensor_microsteps = 0;  // world position of the home sensor (every turn)
  bool wrap_position = false;     // report pos modulo one revolution, as cyclic rotary stages do
  bool checksum_replies = false;  // comm.checksum at power-up
  bool alerts = false;            // comm.alert at power-up
  // Older firmware: the setting is unknown, so `get`/`set comm.checksum` (`comm.alert`) answers
  // RJ BADCOMMAND (the driver must fall back, docs/turntable.md).
  bool no_comm_checksum = false;
  bool no_comm_alert = false;
  std::string device_id = "60001";  // the simulator's own (no real product has this id)
  std::string serial = "1000001";
  std::string firmware = "7.38";
  double supply_voltage_v = 24.0;
  double temperature_c = 32.0;
  double hot_temperature_c = 88.0;  // reported while overheated
  ZaberFaultConfig faults;
};

class ZaberStageSim final : public TableAngleSource {
 public:
  // Starts serving `stream` at once. Throws std::invalid_argument for an inconsistent config,
  // naming the field.
  ZaberStageSim(rig::EventLoop& loop, std::unique_ptr<rig::ByteStream> stream,
                ZaberStageConfig config);
  ~ZaberStageSim() override;
  ZaberStageSim(const ZaberStageSim&) = delete;
  ZaberStageSim& operator=(const ZaberStageSim&) = delete;

  // TableAngleSource: the table angle is the stage's world position, at t_s in RigClock
  // seconds. Exact for any t up to now; beyond, the planned motion extrapolates.
  TableState state(double t_s) const override;
  double motion_start_s() const override;
  double motion_end_s() const override;  // +inf while a `move vel` runs

  // Inspection.
  std::int64_t counter() const;  // what `get pos` reports now
  double world_microsteps(double t_s) const;
  bool busy() const;
  bool homed() const;
  std::vector<std::string> active_warnings() const;  // priority order
  std::int64_t maxspeed() const;
  std::int64_t accel() const;
  const zaber::StageTrajectory& trajectory() const;

  struct Stats {
    std::uint64_t lines = 0;             // command lines received
    std::uint64_t ignored = 0;           // not parsed or bad checksum: no reply
    std::uint64_t replies = 0;           // replies sent
    std::uint64_t replies_dropped = 0;   // by fault injection
    std::uint64_t checksums_broken = 0;  // by fault injection
    std::uint64_t alerts = 0;
  };
  const Stats& stats() const;
  // Every command the stage executed, "move rel 1536000" (without address and id), in order.
  const std::vector<std::string>& executed() const;

  // Fault injection while running.
  void stall_now();
  void set_overheated(bool overheated);
  void set_supply_voltage(double volts);
  void drop_next_replies(int n);
  void break_next_checksums(int n);
  void delay_next_replies(int n, rig::RigClock::duration delay);
  // The reply to the next command whose text starts with `prefix` ("move rel") is lost: the
  // command runs, the host never hears of it.
  void drop_reply_to(const std::string& prefix);
  // The next command whose text starts with `prefix` never arrives (lost on the way).
  void lose_next_command(const std::string& prefix);
  void set_faults(const ZaberFaultConfig& faults);  // replaces the timed faults and rates

  struct Impl;

 private:
  std::shared_ptr<Impl> impl_;
};

}  // namespace imurig::sim
