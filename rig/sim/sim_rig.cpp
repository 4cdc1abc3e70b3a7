#include "rig/sim/sim_rig.hpp"

#include <stdexcept>
#include <utility>

#include "rig/sim/normal.hpp"

namespace imurig::sim {

SimRig::SimRig(rig::EventLoop& loop, SimRigConfig config)
    : loop_(loop), config_(std::move(config)) {
  if (config_.storage_dir.empty()) {
    throw std::invalid_argument(
        "SimRigConfig.storage_dir: the simulated SD card needs a directory");
  }
  // Each part draws from its own stream of the one seed, so changing one fault rate does not
  // change another part's noise.
  config_.stage_link.seed = derive_seed(config_.seed, 11);
  config_.module_link.seed = derive_seed(config_.seed, 12);
  config_.stage.faults.seed = derive_seed(config_.seed, 13);
  config_.driver.degrees_per_microstep = config_.stage.degrees_per_microstep;
  config_.driver.resolution = config_.stage.resolution;

  stage_pipe_ = std::make_unique<rig::MemoryPipe>(loop_, config_.stage_link);
  module_pipe_ = std::make_unique<rig::MemoryPipe>(loop_, config_.module_link);
  stage_ = std::make_unique<ZaberStageSim>(loop_, stage_pipe_->device_end(), config_.stage);

  SimulatedModuleConfig mc;
  mc.sim = config_.sim;
  mc.table = stage_.get();
  mc.storage_dir = config_.storage_dir;
  mc.storage_capacity_bytes = config_.storage_capacity_bytes;
  mc.seed = derive_seed(config_.seed, 14);
  mc.clock_ppm = config_.module_clock_ppm;
  module_ = std::make_unique<SimulatedModule>(loop_, module_pipe_->device_end(), mc);
  world_ = std::make_unique<TurntableWorld>(config_.sim.world, *stage_);

  module_->start();
  if (!loop_.run_until([this] { return module_->ready(); }, rig::RigClock::now() + 10s)) {
    throw std::runtime_error("simulated rig: the module did not finish booting in 10 s");
  }
  stage_host_ = stage_pipe_->host_end();
  module_host_ = module_pipe_->host_end();
  driver_ = std::make_unique<rig::zaber::ZaberDriver>(loop_, *stage_host_, config_.driver);
  client_ = std::make_unique<rig::module::ModuleClient>(loop_, *module_host_, config_.client);
}

SimRig::~SimRig() {
  // Drivers first (they hold the host ends), then the devices.
  client_.reset();
  driver_.reset();
  module_host_.reset();
  stage_host_.reset();
  module_.reset();
  stage_.reset();
}

}  // namespace imurig::sim
