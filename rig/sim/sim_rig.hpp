// The whole simulated rig in one process (docs/architecture.md,
// "One clock, one event loop, one thread"): the simulated Zaber stage and the simulated module on
// in-process serial lines, and the real drivers on the host ends, all on one EventLoop. The module
// senses the stage's own trajectory, so the recording shows exactly what the driver made the table
// do: one clock, one world.
//
// On virtual time a 600 s run simulates in well under a second; the same rig also runs on scaled
// wall time. Everything random is seeded from SimRigConfig::seed (derived streams per part).
#pragma once

#include <filesystem>
#include <memory>

#include "rig/devices/module/module_client.hpp"
#include "rig/devices/turntable/zaber_driver.hpp"
#include "rig/sim/module/simulated_module.hpp"
#include "rig/sim/sim_profiles.hpp"
#include "rig/sim/zaber_stage_sim.hpp"
#include "rig/transport/memory_pipe.hpp"

namespace imurig::sim {

using namespace std::chrono_literals;

struct SimRigConfig {
  SimConfig sim = make_sim_config(SimProfile::kPaper);  // world and BNO055 model
  std::uint64_t seed = 1;
  double module_clock_ppm = 0.0;  // the module's crystal error against the host clock
  ZaberStageConfig stage;
  rig::zaber::DriverConfig driver;
  // The stage's RS-232 line at 115 200 baud; the module's native USB (no pacing). Host timing
  // jitter: each delivery is delayed by latency + U[0, latency_jitter] (set both to model a
  // loaded PC and a USB-serial adapter).
  rig::PipeConfig stage_link = line("turntable", 115200.0);
  rig::PipeConfig module_link = line("module", 0.0);
  std::filesystem::path storage_dir;  // the module's SD card (required)
  std::uint64_t storage_capacity_bytes = 256ull << 20;
  rig::module::ClientOptions client;

  static rig::PipeConfig line(const char* name, double baud) {
    rig::PipeConfig c;
    c.name = name;
    c.baud = baud;
    return c;
  }
};

class SimRig {
 public:
  /// Powers the module and waits (on the loop) until it has booted. Throws std::invalid_argument
  /// for a bad configuration, std::runtime_error if the module does not boot.
  SimRig(rig::EventLoop& loop, SimRigConfig config);
  ~SimRig();
  SimRig(const SimRig&) = delete;
  SimRig& operator=(const SimRig&) = delete;

  rig::zaber::ZaberDriver& table() { return *driver_; }
  rig::module::ModuleClient& module() { return *client_; }
  ZaberStageSim& stage_sim() { return *stage_; }
  SimulatedModule& module_sim() { return *module_; }
  rig::MemoryPipe& stage_pipe() { return *stage_pipe_; }
  rig::MemoryPipe& module_pipe() { return *module_pipe_; }
  const SimRigConfig& config() const { return config_; }
  /// The world the module senses (mounting, radius, field), over the stage's trajectory.
  const TurntableWorld& world() const { return *world_; }

 private:
  rig::EventLoop& loop_;
  SimRigConfig config_;
  std::unique_ptr<rig::MemoryPipe> stage_pipe_;
  std::unique_ptr<rig::MemoryPipe> module_pipe_;
  std::unique_ptr<ZaberStageSim> stage_;
  std::unique_ptr<SimulatedModule> module_;
  std::unique_ptr<TurntableWorld> world_;
  std::unique_ptr<rig::ByteStream> stage_host_;
  std::unique_ptr<rig::ByteStream> module_host_;
  std::unique_ptr<rig::zaber::ZaberDriver> driver_;
  std::unique_ptr<rig::module::ModuleClient> client_;
};

}  // namespace imurig::sim
