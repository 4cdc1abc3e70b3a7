#include "rig/campaign/qemu_session.hpp"

#include "rig/sim/normal.hpp"
#include "rig/transport/serial_stream.hpp"

namespace imurig::campaign {

QemuSession::QemuSession(QemuSessionConfig config)
    : config_(std::move(config)), sim_(sim::make_sim_config(config_.profile)) {
  rig::set_time_mode(rig::TimeMode::kScaledWall, 1.0);
  loop_ = std::make_unique<rig::EventLoop>();
  // The stage exactly as in the all-simulated rig (rig/sim/sim_rig.cpp): its RS-232 line at
  // 115 200 baud, its faults and line on their own seed streams.
  sim::ZaberStageConfig stage;
  stage.faults.seed = sim::derive_seed(config_.seed, 13);
  rig::PipeConfig line;
  line.name = "turntable";
  line.baud = 115200.0;
  line.seed = sim::derive_seed(config_.seed, 11);
  stage_pipe_ = std::make_unique<rig::MemoryPipe>(*loop_, line);
  stage_ = std::make_unique<sim::ZaberStageSim>(*loop_, stage_pipe_->device_end(), stage);

  sim::QemuModuleConfig qc;
  qc.image = config_.image;
  host_ = std::make_unique<sim::QemuModuleHost>(*loop_, sim_.world, *stage_, qc);

  rig::zaber::DriverConfig dc;
  dc.degrees_per_microstep = stage.degrees_per_microstep;
  dc.resolution = stage.resolution;
  stage_host_ = stage_pipe_->host_end();
  driver_ = std::make_unique<rig::zaber::ZaberDriver>(*loop_, *stage_host_, dc);
  rig::SerialSettings link;
  link.path = host_->qemu().link_pty();
  link_ = rig::open_serial(*loop_, link);
  client_ = std::make_unique<rig::module::ModuleClient>(*loop_, *link_);
}

QemuSession::~QemuSession() {
  client_.reset();
  driver_.reset();
  if (link_) link_->close();
  link_.reset();
  stage_host_.reset();
  host_.reset();
  stage_.reset();
  stage_pipe_.reset();
  loop_.reset();
}

EngineConfig QemuSession::engine_config() const {
  EngineConfig c;
  c.rig_kind = db::RigKind::kSimulation;
  c.seed = config_.seed;
  // The world's field is the known reference, as in every simulated campaign (the magnetic
  // reference B0: docs/estimators.md).
  c.truth.truth.b0_world_uT = sim_.world.b0_world_uT;
  c.rig_config = {{"simulation",
                   {{"profile", sim::to_string(config_.profile)},
                    {"seed", config_.seed},
                    {"module", "qemu"},
                    {"image", host_->qemu().image().string()},
                    {"time_scale", 1.0}}}};
  return c;
}

std::unique_ptr<CampaignEngine> QemuSession::make_engine(db::Store& store, EngineConfig config) {
  return std::make_unique<CampaignEngine>(*loop_, *driver_, *client_, store, std::move(config));
}

}  // namespace imurig::campaign
