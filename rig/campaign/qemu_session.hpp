// A campaign on the simulated stage with the QEMU module (`rig run SEQUENCE --sim --module qemu`,
// docs/firmware.md "The QEMU image"): the simulated Zaber stage behind the real driver on an
// in-process line, and the module firmware on QEMU's emulated Cortex-M3 behind the real module
// client on QEMU's pty, its BNO055 fed with the stage's trajectory. QEMU runs on wall time, so
// the session switches the rig clock to scaled wall time at scale 1: a campaign takes as long as
// its sequence says.
#pragma once

#include <cstdint>
#include <filesystem>
#include <memory>

#include "rig/campaign/campaign_engine.hpp"
#include "rig/devices/module/module_client.hpp"
#include "rig/devices/turntable/zaber_driver.hpp"
#include "rig/sim/qemu/qemu_module_host.hpp"
#include "rig/sim/sim_profiles.hpp"
#include "rig/sim/zaber_stage_sim.hpp"
#include "rig/transport/memory_pipe.hpp"

namespace imurig::campaign {

struct QemuSessionConfig {
  std::uint64_t seed = 1;
  sim::SimProfile profile = sim::SimProfile::kPaper;  // the world (mounting, radius, field)
  std::filesystem::path image;                        // empty: the build's image
};

class QemuSession {
 public:
  /// Starts QEMU and waits for the firmware; throws what sim::QemuModule throws.
  explicit QemuSession(QemuSessionConfig config);
  ~QemuSession();

  rig::EventLoop& loop() { return *loop_; }
  sim::QemuModuleHost& module_host() { return *host_; }
  EngineConfig engine_config() const;
  std::unique_ptr<CampaignEngine> make_engine(db::Store& store, EngineConfig config);

 private:
  QemuSessionConfig config_;
  sim::SimConfig sim_;
  std::unique_ptr<rig::EventLoop> loop_;
  std::unique_ptr<rig::MemoryPipe> stage_pipe_;
  std::unique_ptr<sim::ZaberStageSim> stage_;
  std::unique_ptr<sim::QemuModuleHost> host_;
  std::unique_ptr<rig::ByteStream> stage_host_;
  std::unique_ptr<rig::ByteStream> link_;
  std::unique_ptr<rig::zaber::ZaberDriver> driver_;
  std::unique_ptr<rig::module::ModuleClient> client_;
};

}  // namespace imurig::campaign
