#include "rig/campaign/sim_session.hpp"

#include <cmath>
#include <stdexcept>

#include <fmt/format.h>

#include "rig/sim/module/sd_card_dir.hpp"

namespace imurig::campaign {

void check_sim_time_scale(double time_scale, std::string_view what) {
  if (time_scale == 0.0) return;  // virtual time
  if (!std::isfinite(time_scale) || time_scale < kMinTimeScale || time_scale > kMaxTimeScale) {
    throw std::invalid_argument(fmt::format(
        "{} {}: a time scale must be 0 (virtual time) or a finite number from {:g} to {:g}", what,
        time_scale, kMinTimeScale, kMaxTimeScale));
  }
}

SimSession::SimSession(SimSessionConfig config) : config_(std::move(config)) {
  if (config_.storage_dir.empty()) {
    throw std::invalid_argument(
        "SimSessionConfig.storage_dir: the simulated SD card needs a place");
  }
  check_sim_time_scale(config_.time_scale, "SimSessionConfig.time_scale");
  // A fresh card for the campaign, but only in a directory that is a card (or can become one):
  // the card's own files are removed, nothing else (sd_card_dir.hpp, docs/robustness.md).
  sim::claim_sd_card_dir(config_.storage_dir, config_.storage_option);
  sim::clear_sd_card(config_.storage_dir);
  if (config_.time_scale > 0.0) {
    rig::set_paced_virtual_time(config_.time_scale);
  } else {
    rig::set_time_mode(rig::TimeMode::kVirtual);
  }
  loop_ = std::make_unique<rig::EventLoop>();
  sim::SimRigConfig rc;
  rc.sim = sim::make_sim_config(config_.profile);
  rc.seed = config_.seed;
  rc.module_clock_ppm = config_.module_clock_ppm;
  if (config_.host_jitter) {
    rc.stage_link.latency = std::chrono::milliseconds(1);
    rc.stage_link.latency_jitter = std::chrono::milliseconds(3);
    rc.module_link.latency = std::chrono::microseconds(500);
    rc.module_link.latency_jitter = std::chrono::milliseconds(2);
  }
  rc.storage_dir = config_.storage_dir;
  rig_ = std::make_unique<sim::SimRig>(*loop_, rc);
  faults_ = std::make_unique<SimFaultInjector>(*loop_, *rig_, config_.faults);
}

SimSession::~SimSession() {
  faults_.reset();
  rig_.reset();
  loop_.reset();
}

EngineConfig SimSession::engine_config() const {
  EngineConfig c;
  c.rig_kind = db::RigKind::kSimulation;
  c.seed = config_.seed;
  // In simulation the field is known, as a user would give a known field (docs/conventions.md,
  // "Measurements").
  c.truth.truth.b0_world_uT = rig_->config().sim.world.b0_world_uT;
  c.rig_config = {{"simulation",
                   {{"profile", sim::to_string(config_.profile)},
                    {"seed", config_.seed},
                    {"module_clock_ppm", config_.module_clock_ppm},
                    {"host_jitter", config_.host_jitter},
                    {"time_scale", config_.time_scale}}}};
  return c;
}

std::unique_ptr<CampaignEngine> SimSession::make_engine(db::Store& store, EngineConfig config) {
  auto engine = std::make_unique<CampaignEngine>(*loop_, rig_->table(), rig_->module(), store,
                                                 std::move(config));
  engine->subscribe(*faults_);
  faults_->set_recorder([e = engine.get()](EngineEvent event) { e->record(std::move(event)); });
  return engine;
}

}  // namespace imurig::campaign
