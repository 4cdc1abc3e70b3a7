// A real stored run for the pipeline tests and benchmark: the simulated module (the firmware core
// on simulated hardware, virtual time) records while a scripted table turns it, the real client
// downloads the file, and the store gets the exact bytes plus the world's exact truth at every
// gyro time stamp (summary {"b0_world_uT": world B0}). No gtest here: the benchmark uses it too.
#pragma once

#include <unistd.h>

#include <chrono>
#include <cmath>
#include <cstdint>
#include <filesystem>
#include <memory>
#include <optional>
#include <stdexcept>
#include <string>
#include <vector>

#include "db/store.hpp"
#include "estimators/metrics.hpp"
#include "rig/devices/module/download.hpp"
#include "rig/devices/module/module_client.hpp"
#include "rig/module/recording_decoder.hpp"
#include "rig/sim/module/simulated_module.hpp"
#include "rig/sim/table_profile.hpp"
#include "rig/sim/turntable_world.hpp"
#include "rig/transport/memory_pipe.hpp"

namespace imurig::analysis::testing {

struct SimulatedRecording {
  std::vector<std::uint8_t> bytes;      // exactly as downloaded
  std::uint32_t crc32c = 0;             // the module's listing (file check value)
  std::vector<est::TruthSample> truth;  // one per gyro sample (empty for a static record)
  Vec3 b0_world_uT = Vec3::Zero();      // the world's field
  double record_start_world_s = 0.0;    // world time of the first gyro sample
};

/// Records `record_s` on a simulated module (seed `seed`) while `profile` turns the table
/// (nullptr: at rest). World time starts at 0 (virtual clock restarted), so the profile's first
/// rest is shortened by the module's boot (< 1 s).
inline SimulatedRecording record_simulated(const sim::ScriptedProfile* profile, double record_s,
                                           std::uint64_t seed, const std::string& tag) {
  using namespace std::chrono_literals;
  rig::set_time_mode(rig::TimeMode::kVirtual);
  const std::filesystem::path dir = std::filesystem::temp_directory_path() /
                                    ("imurig_pipeline_" + tag + "_" + std::to_string(::getpid()));
  std::filesystem::remove_all(dir);
  SimulatedRecording out;
  {
    rig::EventLoop loop;
    rig::MemoryPipe pipe(loop, rig::PipeConfig{});
    sim::SimulatedModuleConfig config;
    config.storage_dir = dir;
    config.seed = seed;
    config.table = profile;
    sim::SimulatedModule module(loop, pipe.device_end(), config);
    module.start();
    if (!loop.run_until([&] { return module.ready(); }, rig::RigClock::now() + 5s)) {
      throw std::runtime_error("fixture: the simulated module did not boot");
    }
    const std::unique_ptr<rig::ByteStream> host = pipe.host_end();
    rig::module::ModuleClient client(loop, *host);
    const auto started =
        client.start_recording(tag, static_cast<std::uint32_t>(std::lround(record_s * 1000.0)));
    if (!started) throw std::runtime_error("fixture: start: " + started.error().message);
    loop.run_for(std::chrono::duration_cast<rig::RigClock::duration>(
        std::chrono::duration<double>(record_s + 1.0)));
    const auto list = client.list_recordings();
    if (!list) throw std::runtime_error("fixture: list: " + list.error().message);
    std::optional<fw::RecordingInfo> info;
    for (const auto& r : list.value()) {
      if (r.name.view() == tag) info = r;
    }
    if (!info) throw std::runtime_error("fixture: no recording " + tag);
    rig::module::DownloadState state;
    const auto report = rig::module::fetch_recording(client, *info, state);
    if (!report) throw std::runtime_error("fixture: download: " + report.error().message);
    out.bytes = state.data;
    out.crc32c = info->crc32c;
    out.b0_world_uT = config.sim.world.b0_world_uT;

    const module::DecodedRecording decoded = module::decode_recording(out.bytes);
    if (decoded.imu.gyr.empty()) throw std::runtime_error("fixture: no gyro samples decoded");
    out.record_start_world_s = module.world_time_s_of_module_ns(decoded.imu.gyr.front().t_ns);
    if (profile != nullptr) {
      const sim::TurntableWorld world(config.sim.world, *profile);
      out.truth.reserve(decoded.imu.gyr.size());
      for (const TriadSample& g : decoded.imu.gyr) {
        const sim::WorldState s = world.state(module.world_time_s_of_module_ns(g.t_ns));
        est::TruthSample t;
        t.t_ns = g.t_ns;
        t.q_wb = s.q_wb;
        t.table_rate_rad_s = std::abs(s.table.rate_rad_s);
        t.in_motion = s.table.rate_rad_s != 0.0;
        out.truth.push_back(t);
      }
    }
  }
  std::filesystem::remove_all(dir);
  return out;
}

// The shared fixture of the pipeline tests: 120 s on the module, rest 40 s (boot included), two
// revolutions at 90 °/s, rest. Recorded once per test program.
inline constexpr double kTurningRecordS = 120.0;
inline const SimulatedRecording& turning_recording() {
  static const sim::ScriptedProfile profile(
      {sim::ProfilePhase::rest(40.0), sim::ProfilePhase::revolutions_at(90.0 * kDegToRad, 2.0),
       sim::ProfilePhase::rest(100.0)});
  static const SimulatedRecording rec = record_simulated(&profile, kTurningRecordS, 11, "turning");
  return rec;
}

/// A static record at rest (Allan analysis), recorded once per test program.
inline const SimulatedRecording& static_recording() {
  static const SimulatedRecording rec = record_simulated(nullptr, 60.0, 12, "static");
  return rec;
}

struct StoredRun {
  db::RunId run = 0;
  std::optional<db::TruthId> truth;
};

/// Stores `rec` as one run of a new campaign: started, recording (CRC checked against the
/// module's), and for a rotation run its truth.
inline StoredRun store_simulated(db::Store& store, const SimulatedRecording& rec,
                                 const std::string& name, db::RunKind kind, double rate_dps,
                                 std::optional<double> revolutions, double record_s) {
  db::NewCampaign campaign;
  campaign.name = "pipeline-" + name;
  campaign.rig_kind = db::RigKind::kSimulation;
  campaign.program_version = "imurig test";
  campaign.id_seed = 1;
  db::NewRun run;
  run.name = name;
  run.kind = kind;
  run.rate_dps = rate_dps;
  run.revolutions = revolutions;
  run.record_s = record_s;
  const db::CreatedCampaign created = store.create_campaign(campaign, std::span(&run, 1));
  StoredRun out;
  out.run = created.run_ids.front();
  store.mark_run_started(out.run, db::DeviceIdentity{.module_serial = "sim"});
  store.store_recording(out.run, db::NewRecording{.bytes = rec.bytes,
                                                  .source = db::RecordingSource::kSimulation,
                                                  .file_name = name + ".IMR",
                                                  .expected_crc32c = rec.crc32c});
  if (!rec.truth.empty()) {
    out.truth = store.store_truth(
        out.run,
        db::NewTruth{.method = "simulation",
                     .series = rec.truth,
                     .summary = {{"b0_world_uT",
                                  {rec.b0_world_uT.x(), rec.b0_world_uT.y(), rec.b0_world_uT.z()}}},
                     .program_version = "imurig test"});
  }
  return out;
}

}  // namespace imurig::analysis::testing
