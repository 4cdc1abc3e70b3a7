// `rig sim`: a simulated rig in its own process, on pseudo-terminals, on scaled wall time
// (docs/turntable.md, "`rig sim`"; docs/transport.md, "Time: one clock, two modes"). It prints one
// line per device,
//
//   turntable serial:///dev/pts/7?baud=115200
//   module serial:///dev/pts/8?baud=115200
//
// then `ready`, and serves until SIGINT/SIGTERM or --duration, so the real drivers can be pointed
// at it with serial URLs exactly as at the lab bench: `rig table --port serial:///dev/pts/7 ...`,
// `rig module --port serial:///dev/pts/8 ...`.
// Fault times (--stall-at-s, --overheat, --low-voltage) are seconds of the simulation's clock,
// which starts at zero when the process starts and runs --time-scale times faster than the wall.
//
// `--module qemu` serves the firmware on an emulated Cortex-M3 instead (QEMU's mps2-an385 board,
// docs/firmware.md "The QEMU image"): the module line then names the pty of the board's UART0,
// the BNO055 inside the image senses the stage's trajectory through the motion feed, and time is
// the wall clock (--time-scale 1).
//
// One clock, one world: the module's simulated BNO055 senses the stage's own trajectory
// (ZaberStageSim is the TableAngleSource), so a recording made while `rig table` turns the stage
// sees exactly that rotation. The module's SD card is a directory (--sd-dir) that outlives the
// process.
#include <atomic>
#include <chrono>
#include <cmath>
#include <filesystem>
#include <iostream>
#include <memory>
#include <optional>
#include <stdexcept>
#include <string>
#include <vector>

#include <fmt/format.h>
#include <boost/asio/signal_set.hpp>

#include "rig/campaign/sim_session.hpp"
#include "rig/cli/commands.hpp"
#include "rig/cli/option_checks.hpp"
#include "rig/devices/turntable/zaber_driver.hpp"
#include "rig/sim/line_noise_stream.hpp"
#include "rig/sim/module/sd_card_dir.hpp"
#include "rig/sim/module/simulated_module.hpp"
#include "rig/sim/qemu/qemu_module_host.hpp"
#include "rig/sim/sim_profiles.hpp"
#include "rig/sim/zaber_stage_sim.hpp"
#include "rig/transport/event_loop.hpp"
#include "rig/transport/pty_pair.hpp"

namespace imurig::cli {
namespace {

struct SimOptions {
  double time_scale = 1.0;
  std::uint64_t seed = 1;
  double duration_s = 0.0;
  int device = 1;
  double deg_per_microstep = rig::zaber::kDefaultDegreesPerMicrostep;
  std::optional<double> maxspeed_dps;
  double power_up_deg = 0.0;
  bool wrap = false;
  std::optional<double> stall_at_s;
  std::optional<double> stall_at_deg;
  std::vector<double> overheat;     // start, duration
  std::vector<double> low_voltage;  // start, duration
  double drop_reply_rate = 0.0;
  double bad_checksum_rate = 0.0;
  double garble_rate = 0.0;
  double drop_byte_rate = 0.0;
  bool no_module = false;
  std::string module = "sim";  // sim: the simulated module; qemu: the firmware image in QEMU
  std::string qemu_image;      // empty: the image the build made
  std::string sd_dir;          // empty: <temp>/imurig-sim-sd-<uid>
  double clock_ppm = 0.0;
};

std::optional<sim::FaultWindow> window(const std::vector<double>& v, const char* option) {
  if (v.empty()) return std::nullopt;
  if (v.size() != 2 || !(v[0] >= 0.0) || !(v[1] > 0.0)) {
    throw UsageError(std::string(option) +
                     " takes START,DURATION in simulated seconds (START >= 0, "
                     "DURATION > 0)");
  }
  return sim::FaultWindow{v[0], v[1]};
}

void check_rate(double r, const char* option) {
  if (!(r >= 0.0 && r <= 1.0)) {
    throw UsageError(std::string(option) + " must be a probability in [0, 1]");
  }
}

sim::ZaberStageConfig stage_config(const SimOptions& o) {
  if (!(o.deg_per_microstep > 0.0) || !std::isfinite(o.deg_per_microstep)) {
    throw UsageError("--deg-per-microstep must be finite and > 0");
  }
  check_rate(o.drop_reply_rate, "--drop-reply-rate");
  check_rate(o.bad_checksum_rate, "--bad-checksum-rate");
  sim::ZaberStageConfig c;
  c.device_address = o.device;
  c.degrees_per_microstep = o.deg_per_microstep;
  c.microsteps_per_revolution = std::llround(360.0 / o.deg_per_microstep);
  const double velocity_unit = rig::zaber::kVelocityUnitsPerMicrostepPerS / o.deg_per_microstep;
  if (o.maxspeed_dps) {
    if (!(*o.maxspeed_dps > 0.0)) throw UsageError("--maxspeed-dps must be > 0");
    c.maxspeed = std::llround(*o.maxspeed_dps * velocity_unit);
    c.maxspeed_limit = std::max(c.maxspeed_limit, c.maxspeed);
  }
  c.power_up_microsteps = std::llround(o.power_up_deg / o.deg_per_microstep);
  c.wrap_position = o.wrap;
  c.faults.seed = o.seed;
  c.faults.stall_at_s = o.stall_at_s;
  c.faults.stall_at_deg = o.stall_at_deg;
  c.faults.overheat = window(o.overheat, "--overheat");
  c.faults.low_voltage = window(o.low_voltage, "--low-voltage");
  c.faults.drop_reply_rate = o.drop_reply_rate;
  c.faults.bad_checksum_rate = o.bad_checksum_rate;
  return c;
}

void run_sim(const SimOptions& o) {
  if (o.time_scale == 0.0) throw UsageError("--time-scale: rig sim needs 0.1 to 1000");
  campaign::check_sim_time_scale(o.time_scale, "--time-scale");
  const bool qemu = !o.no_module && o.module == "qemu";
  if (qemu && o.time_scale != 1.0) {
    throw UsageError(fmt::format(
        "--time-scale {}: --module qemu runs on wall time (QEMU's clock), so it needs 1",
        o.time_scale));
  }
  if (qemu && (!o.sd_dir.empty() || o.clock_ppm != 0.0)) {
    throw UsageError(
        "--sd-dir and --clock-ppm are the simulated module's: --module qemu records into the "
        "image's RAM on QEMU's clock");
  }
  if (!(o.duration_s >= 0.0)) throw UsageError("--duration must be >= 0");
  check_rate(o.garble_rate, "--garble-rate");
  check_rate(o.drop_byte_rate, "--drop-byte-rate");
  const sim::ZaberStageConfig config = stage_config(o);

  rig::set_time_mode(rig::TimeMode::kScaledWall, o.time_scale);
  rig::EventLoop loop;
  rig::PtyPair table_pty(loop);
  // The same seed drives the stage's faults and the line's, on separate streams.
  const rig::LineFaults noise{o.garble_rate, o.drop_byte_rate};
  sim::ZaberStageSim stage(loop,
                           std::make_unique<sim::LineNoiseStream>(table_pty.master(), noise, noise,
                                                                  o.seed ^ 0x9E3779B97F4A7C15ULL),
                           config);

  // The module on its own pty, its line noise on its own seed stream.
  std::optional<rig::PtyPair> module_pty;
  std::unique_ptr<sim::SimulatedModule> module;
  std::unique_ptr<sim::QemuModuleHost> qemu_module;
  std::filesystem::path sd_dir;
  if (qemu) {
    sim::QemuModuleConfig qc;
    qc.image = o.qemu_image;
    qemu_module = std::make_unique<sim::QemuModuleHost>(
        loop, sim::make_sim_config(sim::SimProfile::kPaper).world, stage, qc);
  } else if (!o.no_module) {
    module_pty.emplace(loop);
    sim::SimulatedModuleConfig mc;
    mc.table = &stage;
    mc.seed = o.seed;
    mc.clock_ppm = o.clock_ppm;
    sd_dir = o.sd_dir.empty() ? sim::default_sd_card_dir("imurig-sim-sd")
                              : std::filesystem::path(o.sd_dir);
    sim::claim_sd_card_dir(sd_dir, o.sd_dir.empty() ? "rig sim's default card" : "--sd-dir");
    mc.storage_dir = sd_dir;
    module = std::make_unique<sim::SimulatedModule>(
        loop,
        std::make_unique<sim::LineNoiseStream>(module_pty->master(), noise, noise,
                                               o.seed ^ 0xD1B54A32D192ED03ULL),
        mc);
    module->start();
    // `ready` means ready: the firmware first boots (BNO055 power-on reset and configuration, card
    // scan) and answers `busy` until then, as a board that was just plugged in.
    if (!loop.run_until([&] { return module->ready(); },
                        rig::RigClock::now() + std::chrono::seconds(10))) {
      throw std::runtime_error("rig sim: the simulated module did not finish booting in 10 s");
    }
  }

  std::atomic<bool> stop{false};
  boost::asio::signal_set signals(loop.context(), SIGINT, SIGTERM);
  signals.async_wait([&](const boost::system::error_code& ec, int) {
    if (!ec) stop = true;
  });

  std::cout << "turntable serial://" << table_pty.slave_path() << "?baud=115200\n";
  if (module_pty) {
    std::cout << "module serial://" << module_pty->slave_path() << "?baud=115200\n"
              << "module storage " << sd_dir.string() << "\n";
  }
  if (qemu_module) {
    std::cout << "module serial://" << qemu_module->qemu().link_pty() << "?baud=115200\n"
              << "module qemu " << qemu_module->qemu().image().string() << " (pid "
              << qemu_module->qemu().pid() << ")\n"
              << "module console " << qemu_module->qemu().console_path().string() << "\n";
  }
  std::cout << fmt::format("time scale {} (simulated seconds per wall second), seed {}\n",
                           o.time_scale, o.seed)
            << "ready" << std::endl;

  const auto deadline =
      o.duration_s > 0.0
          ? rig::RigClock::now() + std::chrono::nanoseconds(std::llround(o.duration_s * 1e9))
          : rig::RigClock::time_point::max();
  loop.run_until([&] { return stop.load(); }, deadline);
  signals.cancel();
  const auto& s = stage.stats();
  std::cout << fmt::format(
                   "stopped at t = {:.3f} s: {} command lines, {} replies ({} dropped), {} "
                   "alerts, table at {:.6f}°",
                   rig::seconds_since_start(rig::RigClock::now()), s.lines, s.replies,
                   s.replies_dropped, s.alerts,
                   static_cast<double>(stage.counter()) * config.degrees_per_microstep)
            << std::endl;
}

void add_sim_command(CLI::App& app) {
  auto o = std::make_shared<SimOptions>();
  CLI::App* cmd = app.add_subcommand(
      "sim",
      "Run a simulated rig (Zaber turntable and IMU module) on pseudo-terminals, on scaled wall "
      "time; prints the serial URLs to point drivers at");
  cmd->add_option("--time-scale", o->time_scale, "Simulated seconds per wall second (0.1 to 1000)")
      ->check(time_scale_check(false))
      ->capture_default_str();
  cmd->add_option("--seed", o->seed, "Seed of every fault's random source")
      ->check(seed_check())
      ->capture_default_str();
  cmd->add_option("--duration", o->duration_s,
                  "Stop after this many simulated seconds (0: run until SIGINT/SIGTERM)")
      ->check(finite_in(0.0, 1e9))
      ->capture_default_str();
  cmd->add_option("--device", o->device, "The stage's daisy-chain address")
      ->check(count_in(1, 99))
      ->capture_default_str();
  cmd->add_option("--deg-per-microstep", o->deg_per_microstep, "The stage's resolution")
      ->check(finite_in(1e-9, 360.0))
      ->capture_default_str();
  cmd->add_option("--maxspeed-dps", o->maxspeed_dps,
                  "The stage's power-up maxspeed in °/s (default 360)")
      ->check(finite_in(1e-6, 1e5));
  cmd->add_option("--power-up-deg", o->power_up_deg, "Table angle at power-up")
      ->check(finite_in(-1e6, 1e6))
      ->capture_default_str();
  cmd->add_flag("--wrap", o->wrap, "Report the position modulo one turn (cyclic stage)");
  cmd->add_option("--stall-at-s", o->stall_at_s, "Stall (FS) at this simulated time, if moving")
      ->check(finite_in(0.0, 1e9));
  cmd->add_option("--stall-at-deg", o->stall_at_deg,
                  "Stall (FS) when the position passes this angle (° from home)")
      ->check(finite_in(-1e9, 1e9));
  cmd->add_option("--overheat", o->overheat, "Overheat (FD, WT) from START for DURATION s")
      ->delimiter(',')
      ->expected(2)
      ->check(finite_in(0.0, 1e9));
  cmd->add_option("--low-voltage", o->low_voltage,
                  "Supply voltage out of range (WV) from START for DURATION s")
      ->delimiter(',')
      ->expected(2)
      ->check(finite_in(0.0, 1e9));
  cmd->add_option("--drop-reply-rate", o->drop_reply_rate, "Probability of a missing reply")
      ->check(finite_in(0.0, 1.0))
      ->capture_default_str();
  cmd->add_option("--bad-checksum-rate", o->bad_checksum_rate,
                  "Probability of a wrong :CC on a checksummed reply")
      ->check(finite_in(0.0, 1.0))
      ->capture_default_str();
  cmd->add_option("--garble-rate", o->garble_rate, "Probability per byte of corruption")
      ->check(finite_in(0.0, 1.0))
      ->capture_default_str();
  cmd->add_option("--drop-byte-rate", o->drop_byte_rate, "Probability per byte of losing it")
      ->check(finite_in(0.0, 1.0))
      ->capture_default_str();
  cmd->add_flag("--no-module", o->no_module, "Simulate the turntable alone");
  cmd->add_option("--module", o->module,
                  "sim: the simulated module; qemu: the firmware image on QEMU's mps2-an385 "
                  "(wall time, --time-scale 1)")
      ->check(CLI::IsMember({"sim", "qemu"}))
      ->capture_default_str();
  cmd->add_option(
      "--qemu-image", o->qemu_image,
      "The QEMU firmware image (default: the one the build made, or $IMURIG_QEMU_IMAGE)");
  cmd->add_option("--sd-dir", o->sd_dir,
                  "The simulated module's SD card (a directory: new, empty, or a card rig made "
                  "before; default <temp>/imurig-sim-sd-<uid>)");
  cmd->add_option("--clock-ppm", o->clock_ppm,
                  "The module's clock error against the rig clock, ppm")
      ->check(finite_in(-10000.0, 10000.0))
      ->capture_default_str();
  cmd->callback([o] { run_sim(*o); });
}

const CommandRegistration kSimRegistration{65, add_sim_command};

}  // namespace
}  // namespace imurig::cli
