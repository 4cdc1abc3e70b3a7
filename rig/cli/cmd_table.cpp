// `rig table --port URL identify|home|rate DPS|turn REVS --rate DPS|stop|estop|pos|warnings|clear`:
// drives the turntable through the Zaber ASCII driver (docs/turntable.md).
//
// --port takes a connection string (docs/transport.md): serial:///dev/ttyUSB0, /dev/ttyUSB0,
// usb:VID:PID, or sim: / sim:zaber?key=value for an in-process simulated stage on virtual time
// (it lives as long as this process: each invocation powers up a fresh stage).
#include <chrono>
#include <cmath>
#include <iostream>
#include <memory>
#include <optional>
#include <set>
#include <stdexcept>
#include <string>
#include <variant>

#include <fmt/format.h>

#include "rig/cli/commands.hpp"
#include "rig/cli/option_checks.hpp"
#include "rig/devices/turntable/turntable_config.hpp"
#include "rig/devices/turntable/zaber_driver.hpp"
#include "rig/io/json_output.hpp"
#include "rig/sim/zaber_stage_sim.hpp"
#include "rig/transport/connection_string.hpp"
#include "rig/transport/memory_pipe.hpp"
#include "rig/transport/serial_stream.hpp"

namespace imurig::cli {
namespace {

using rig::zaber::ZaberDriver;

struct TableOptions {
  std::string config_file;
  std::set<std::string> given;  // options named on the command line: they override the file
  std::string port;
  int device = 1;
  int axis = 1;
  double deg_per_microstep = rig::zaber::kDefaultDegreesPerMicrostep;
  int resolution = rig::zaber::kDefaultResolution;
  long long cycle = 0;
  int timeout_ms = 200;
  int attempts = 3;
  bool no_checksums = false;
  std::optional<double> accel_dps2;
  double max_accel_dps2 = 0.0;
  double rate_dps = 0.0;
  double revolutions = 0.0;
  std::optional<double> duration_s;
  double poll_hz = 50.0;
  double time_scale = 1.0;
  std::string format = "table";
};

enum class Action { kIdentify, kHome, kRate, kTurn, kStop, kEstop, kPos, kWarnings, kClear };

double parse_number(const std::string& key, const std::string& value) {
  std::size_t used = 0;
  double v = 0.0;
  try {
    v = std::stod(value, &used);
  } catch (const std::exception&) {
    used = 0;
  }
  if (used != value.size() || !std::isfinite(v)) {
    throw std::invalid_argument("sim:zaber option " + key + "=" + value + ": not a number");
  }
  return v;
}

// The in-process simulated stage's options (sim:zaber?key=value&...).
struct SimSetup {
  sim::ZaberStageConfig stage;
  double baud = 115200.0;
};

SimSetup sim_setup(const rig::SimTarget& target, const TableOptions& o) {
  if (!target.name.empty() && target.name != "zaber") {
    throw UsageError("--port sim:" + target.name +
                     ": not a turntable simulator (use sim: or sim:zaber)");
  }
  SimSetup s;
  s.stage.degrees_per_microstep = o.deg_per_microstep;
  s.stage.microsteps_per_revolution = std::llround(360.0 / o.deg_per_microstep);
  s.stage.device_address = o.device;
  s.stage.resolution = o.resolution;
  const double velocity_unit = 1.6384 / o.deg_per_microstep;  // data per °/s
  for (const auto& [key, value] : target.options) {
    const double v = parse_number(key, value);
    if (key == "seed") {
      s.stage.faults.seed = static_cast<std::uint64_t>(v);
    } else if (key == "baud") {
      s.baud = v;
    } else if (key == "power_up_deg") {
      s.stage.power_up_microsteps = std::llround(v / o.deg_per_microstep);
    } else if (key == "maxspeed_dps") {
      s.stage.maxspeed = std::llround(v * velocity_unit);
      s.stage.maxspeed_limit = std::max(s.stage.maxspeed_limit, s.stage.maxspeed);
    } else if (key == "stall_at_s") {
      s.stage.faults.stall_at_s = v;
    } else if (key == "stall_at_deg") {
      s.stage.faults.stall_at_deg = v;
    } else if (key == "wrap") {
      s.stage.wrap_position = v != 0.0;
    } else if (key == "drop_reply_rate") {
      s.stage.faults.drop_reply_rate = v;
    } else if (key == "bad_checksum_rate") {
      s.stage.faults.bad_checksum_rate = v;
    } else if (key == "old_firmware") {
      s.stage.no_comm_checksum = s.stage.no_comm_alert = v != 0.0;
    } else {
      throw UsageError("--port " + rig::to_connection_string(target) + ": option '" + key +
                       "' unknown (known: seed, baud, power_up_deg, maxspeed_dps, "
                       "stall_at_s, stall_at_deg, wrap, drop_reply_rate, "
                       "bad_checksum_rate, old_firmware)");
    }
  }
  return s;
}

std::string reading_text(const rig::PositionReading& r) {
  return fmt::format("{:.6f}° ({} microsteps) at t = {:.6f} s ± {:.2f} ms, {}, warning {}",
                     r.degrees, r.microsteps, rig::seconds_since_start(r.t_host),
                     std::chrono::duration<double, std::milli>(r.uncertainty).count(),
                     r.busy ? "BUSY" : "IDLE", r.top_warning);
}

nlohmann::ordered_json reading_json(const rig::PositionReading& r) {
  return {{"degrees", r.degrees},
          {"microsteps", r.microsteps},
          {"t_s", rig::seconds_since_start(r.t_host)},
          {"uncertainty_ms", std::chrono::duration<double, std::milli>(r.uncertainty).count()},
          {"busy", r.busy},
          {"warning", r.top_warning}};
}

template <typename T>
T value_or_throw(rig::Result<T> r) {
  if (!r) throw std::runtime_error(r.error().message);
  return std::move(r.value());
}
void value_or_throw(rig::Result<void> r) {
  if (!r) throw std::runtime_error(r.error().message);
}

void run_action(rig::EventLoop& loop, ZaberDriver& driver, const TableOptions& o, Action action,
                bool simulated) {
  const auto id = value_or_throw(driver.identify());
  for (const std::string& note : id.fallbacks) std::cerr << "warning: " << note << "\n";
  rig::WaitOptions wait;
  wait.poll_period = std::chrono::nanoseconds(std::llround(1e9 / o.poll_hz));
  if (o.accel_dps2 &&
      (action == Action::kRate || action == Action::kTurn || action == Action::kHome)) {
    value_or_throw(driver.set_acceleration(*o.accel_dps2));
  }
  const auto emit = [&o](const nlohmann::ordered_json& record) {
    io::write_json_result(std::cout, record, io::parse_output_format(o.format));
  };
  switch (action) {
    case Action::kIdentify: {
      const auto limits = value_or_throw(driver.limits());
      if (o.format != "table") {
        emit({{"port", id.port},
              {"device", id.device},
              {"axis", id.axis},
              {"device_id", id.device_id},
              {"serial", id.serial},
              {"firmware", id.firmware},
              {"degrees_per_microstep", id.degrees_per_microstep},
              {"microsteps_per_revolution", id.microsteps_per_revolution},
              {"max_rate_dps", limits.max_rate_dps},
              {"accel_dps2", limits.accel_dps2},
              {"homed", id.homed},
              {"warnings", id.warnings.summary()}});
        return;
      }
      std::cout << "port           " << id.port << "\n"
                << "device, axis   " << id.device << ", " << id.axis << "\n"
                << "device id      " << id.device_id << "\n"
                << "serial         " << id.serial << "\n"
                << "firmware       " << id.firmware << "\n"
                << fmt::format("resolution     {:.9f}°/microstep, {} microsteps/turn\n",
                               id.degrees_per_microstep, id.microsteps_per_revolution)
                << fmt::format("max rate       {:.3f} °/s\n", limits.max_rate_dps)
                << fmt::format("acceleration   {:.3f} °/s²\n", limits.accel_dps2)
                << "homed          " << (id.homed ? "yes" : "no") << "\n"
                << "warnings       " << id.warnings.summary() << "\n";
      return;
    }
    case Action::kHome:
      value_or_throw(driver.home(wait));
      if (o.format != "table") {
        emit({{"action", "home"}, {"position", reading_json(value_or_throw(driver.position()))}});
        return;
      }
      std::cout << "homed: " << reading_text(value_or_throw(driver.position())) << "\n";
      return;
    case Action::kRate: {
      value_or_throw(driver.move_velocity(o.rate_dps));
      if (!o.duration_s && o.format != "table") {
        emit({{"action", "rate"}, {"rate_dps", o.rate_dps}, {"until", "rig table stop"}});
        return;
      }
      if (!o.duration_s) {
        std::cout << fmt::format("moving at {:.3f} °/s until `rig table stop`", o.rate_dps)
                  << (simulated ? " (the simulated stage ends with this process)" : "") << "\n";
        return;
      }
      const auto until =
          rig::RigClock::now() + std::chrono::nanoseconds(std::llround(*o.duration_s * 1e9));
      auto next = rig::RigClock::now();
      std::size_t samples = 0;
      while (rig::RigClock::now() < until) {
        value_or_throw(driver.poll());
        ++samples;
        next += wait.poll_period;
        loop.run_until([] { return false; }, next);  // other work on the loop runs meanwhile
      }
      value_or_throw(driver.stop());
      const auto end = value_or_throw(driver.wait_until_idle(wait));
      if (o.format != "table") {
        emit({{"action", "rate"},
              {"rate_dps", o.rate_dps},
              {"duration_s", *o.duration_s},
              {"read_backs", samples},
              {"stopped_at", reading_json(end)}});
        return;
      }
      std::cout << fmt::format("ran {:.3f} s at {:.3f} °/s ({} read-backs), stopped at ",
                               *o.duration_s, o.rate_dps, samples)
                << reading_text(end) << "\n";
      return;
    }
    case Action::kTurn: {
      const auto start = value_or_throw(driver.position());
      value_or_throw(driver.move_revolutions(o.revolutions, o.rate_dps));
      std::size_t samples = 0;
      wait.on_sample = [&](const rig::PositionReading&) { ++samples; };
      const auto end = value_or_throw(driver.wait_until_idle(wait));
      const auto target = driver.target_microsteps();
      if (o.format != "table") {
        emit({{"action", "turn"},
              {"revolutions", o.revolutions},
              {"rate_dps", o.rate_dps},
              {"from", reading_json(start)},
              {"to", reading_json(end)},
              {"microsteps_moved", end.microsteps - start.microsteps},
              {"on_target", target && *target == end.microsteps},
              {"read_backs", samples}});
        return;
      }
      std::cout << "from " << reading_text(start) << "\n"
                << "to   " << reading_text(end) << "\n"
                << fmt::format(
                       "turned {} rev at {:.3f} °/s: {:+d} microsteps, {} ({} read-backs)",
                       o.revolutions, o.rate_dps, end.microsteps - start.microsteps,
                       target && *target == end.microsteps ? "exactly on target" : "OFF TARGET",
                       samples)
                << "\n";
      return;
    }
    case Action::kStop:
      value_or_throw(driver.stop());
      if (o.format != "table") {
        emit({{"action", "stop"}});
        return;
      }
      std::cout << "stopping (decelerating)\n";
      return;
    case Action::kEstop:
      value_or_throw(driver.emergency_stop());
      if (o.format != "table") {
        emit({{"action", "estop"}});
        return;
      }
      std::cout << "emergency stop\n";
      return;
    case Action::kPos: {
      const auto reading = value_or_throw(driver.position());
      if (o.format != "table") {
        emit(reading_json(reading));
        return;
      }
      std::cout << reading_text(reading) << "\n";
      return;
    }
    case Action::kWarnings: {
      const auto st = value_or_throw(driver.status());
      if (o.format != "table") {
        emit({{"busy", st.busy}, {"warnings", st.warnings.summary()}});
        return;
      }
      std::cout << (st.busy ? "BUSY" : "IDLE") << ", warnings: " << st.warnings.summary() << "\n";
      return;
    }
    case Action::kClear: {
      const auto r = driver.clear_warnings();
      const auto st = value_or_throw(driver.status());
      if (o.format != "table") {
        emit({{"action", "clear"}, {"warnings_after", st.warnings.summary()}});
      } else {
        std::cout << "after clearing: " << st.warnings.summary() << "\n";
      }
      value_or_throw(r);
      return;
    }
  }
}

void run_table(const TableOptions& o, Action action) {
  if (!(o.poll_hz > 0.0) || o.poll_hz > 1000.0) {
    throw UsageError("--poll-hz must be in (0, 1000]");
  }
  // The rig configuration file first (docs/turntable.md, "Rig configuration"), then every option
  // named on the command line.
  rig::zaber::TurntableConfig file;
  if (!o.config_file.empty()) file = rig::zaber::load_turntable_config(o.config_file);
  rig::zaber::DriverConfig config = file.driver;
  auto given = [&](const char* name) { return o.config_file.empty() || o.given.count(name) > 0; };
  const std::string port = o.given.count("--port") > 0 ? o.port : file.port;
  if (port.empty()) {
    throw UsageError("--port is required (or a 'port:' in the --config file)");
  }
  if (given("--device")) config.device = o.device;
  if (given("--axis")) config.axis = o.axis;
  if (given("--deg-per-microstep")) config.degrees_per_microstep = o.deg_per_microstep;
  if (given("--resolution")) config.resolution = o.resolution;
  if (given("--cycle")) config.position_cycle_microsteps = o.cycle;
  if (given("--timeout-ms")) config.reply_timeout = std::chrono::milliseconds(o.timeout_ms);
  if (given("--attempts")) config.max_attempts = o.attempts;
  if (given("--no-checksums")) config.checksums = !o.no_checksums;
  if (given("--max-accel")) config.max_accel_dps2 = o.max_accel_dps2;
  config.validate();

  const rig::ConnectionTarget target = rig::parse_connection_string(port);
  if (const auto* sim_target = std::get_if<rig::SimTarget>(&target)) {
    TableOptions effective = o;  // the simulated stage is built like the configured one
    effective.device = config.device;
    effective.deg_per_microstep = config.degrees_per_microstep;
    effective.resolution = config.resolution;
    const SimSetup setup = sim_setup(*sim_target, effective);
    rig::set_time_mode(rig::TimeMode::kVirtual);
    rig::EventLoop loop;
    rig::PipeConfig pipe_config;
    pipe_config.baud = setup.baud;
    pipe_config.name = "zaber";
    rig::MemoryPipe pipe(loop, pipe_config);
    auto host = pipe.host_end();
    sim::ZaberStageSim stage(loop, pipe.device_end(), setup.stage);
    ZaberDriver driver(loop, *host, config);
    run_action(loop, driver, o, action, true);
    return;
  }
  if (!(o.time_scale > 0.0) || o.time_scale > 1000.0) {
    throw UsageError("--time-scale must be in (0, 1000]");
  }
  // 1 at the bench; against `rig sim --time-scale N`, N: the driver's timeouts, poll period and
  // read-back plausibility are in the stage's time.
  rig::set_time_mode(rig::TimeMode::kScaledWall, o.time_scale);
  rig::EventLoop loop;
  auto stream = rig::open_serial(loop, rig::serial_settings(target));
  ZaberDriver driver(loop, *stream, config);
  run_action(loop, driver, o, action, false);
}

void add_table_command(CLI::App& app) {
  auto o = std::make_shared<TableOptions>();
  CLI::App* cmd = app.add_subcommand(
      "table", "Drive the turntable (Zaber ASCII): identify, home, rotate, read back, faults");
  cmd->add_option("--port", o->port,
                  "Connection string: serial:///dev/ttyUSB0, /dev/ttyUSB0, usb:VID:PID, or sim: "
                  "/ sim:zaber?key=value (in-process simulated stage, virtual time)");
  cmd->add_option("--config", o->config_file,
                  "Rig configuration file (YAML, a 'turntable:' section); options named here "
                  "override it");
  cmd->add_option("--device", o->device, "Daisy-chain address 1..99")
      ->check(count_in(1, 99))
      ->capture_default_str();
  cmd->add_option("--axis", o->axis, "Axis number")->check(count_in(0, 9))->capture_default_str();
  cmd->add_option("--deg-per-microstep", o->deg_per_microstep,
                  "Stage resolution from its data sheet (X-RSW60: 0.000234375)")
      ->check(finite_in(1e-9, 360.0))
      ->capture_default_str();
  cmd->add_option("--resolution", o->resolution,
                  "Microsteps per step that --deg-per-microstep refers to")
      ->check(count_in(1, 256))
      ->capture_default_str();
  cmd->add_option("--cycle", o->cycle,
                  "Microsteps after which the device's position wraps (0: it does not)")
      ->capture_default_str();
  cmd->add_option("--timeout-ms", o->timeout_ms, "Reply timeout")
      ->check(count_in(10, 60000))
      ->capture_default_str();
  cmd->add_option("--attempts", o->attempts, "Sends of an idempotent request")
      ->check(count_in(1, 100))
      ->capture_default_str();
  add_format_option(cmd, o->format);
  cmd->add_flag("--no-checksums", o->no_checksums, "Do not use :CC checksums (not recommended)");
  cmd->add_option("--accel", o->accel_dps2, "Set this acceleration (°/s²) before moving")
      ->check(finite_in(1e-3, 1e5));
  cmd->add_option("--max-accel", o->max_accel_dps2, "Rig limit on the acceleration (°/s², 0: none)")
      ->check(finite_in(0.0, 1e5))
      ->capture_default_str();
  cmd->add_option("--poll-hz", o->poll_hz, "Read-back rate during motion")
      ->check(finite_in(0.1, 1000.0))
      ->capture_default_str();
  cmd->add_option("--time-scale", o->time_scale,
                  "Rig seconds per wall second on a serial port: 1 at the bench, the simulator's "
                  "--time-scale against `rig sim`")
      ->check(time_scale_check(false))
      ->capture_default_str();
  cmd->require_subcommand(1);

  auto action = [&](const char* name, const char* help, Action a) {
    CLI::App* sub = cmd->add_subcommand(name, help);
    sub->callback([o, a, cmd] {
      for (const CLI::Option* opt : cmd->get_options()) {
        if (opt->count() > 0) o->given.insert(opt->get_name());
      }
      run_table(*o, a);
    });
    return sub;
  };
  action("identify", "Identity, resolution, limits, warnings", Action::kIdentify);
  action("home", "Home the stage (sets the reference position, clears WR)", Action::kHome);
  CLI::App* rate = action("rate", "Rotate at a constant signed rate (move vel)", Action::kRate);
  rate->add_option("DPS", o->rate_dps, "Rate in °/s, signed")
      ->check(finite_in(-1e5, 1e5))
      ->required();
  rate->add_option("--duration", o->duration_s,
                   "Run this long (s), polling, then stop; without it the stage keeps turning")
      ->check(finite_in(0.0, 1e7));
  CLI::App* turn =
      action("turn", "Turn exactly REVS revolutions (move rel), polling until done", Action::kTurn);
  turn->add_option("REVS", o->revolutions, "Revolutions, > 0")
      ->check(finite_in(1e-9, 1e6))
      ->required();
  turn->add_option("--rate", o->rate_dps, "Rate in °/s; its sign gives the direction")
      ->check(finite_in(-1e5, 1e5))
      ->required();
  action("stop", "Decelerated stop", Action::kStop);
  action("estop", "Emergency stop", Action::kEstop);
  action("pos", "Position read-back with its host timestamp", Action::kPos);
  action("warnings", "Active warning flags", Action::kWarnings);
  action("clear", "Clear the persisting warnings (the only way out of a fault)", Action::kClear);
}

const CommandRegistration kTableRegistration{60, add_table_command};

}  // namespace
}  // namespace imurig::cli
