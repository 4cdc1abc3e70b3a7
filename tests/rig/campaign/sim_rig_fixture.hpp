// A simulated rig on virtual time with the truth test's disturbances (docs/campaign.md,
// "Truth on the rig"): the `paper` profile, a module clock 50 ppm fast, and host timing jitter on
// both serial lines.
#pragma once

#include <gtest/gtest.h>

#include <filesystem>
#include <memory>
#include <string>

#include "rig/campaign/run_recorder.hpp"
#include "rig/sim/sim_rig.hpp"
#include "sequences/sequence.hpp"

namespace imurig::campaign::testing {

inline std::filesystem::path fresh_dir(const std::string& name) {
  const auto dir = std::filesystem::path(::testing::TempDir()) / ("imurig_" + name);
  std::filesystem::remove_all(dir);
  std::filesystem::create_directories(dir);
  return dir;
}

inline sim::SimRigConfig disturbed_rig_config(const std::string& name, std::uint64_t seed) {
  sim::SimRigConfig c;
  c.seed = seed;
  c.module_clock_ppm = 50.0;
  // A loaded PC behind a USB-serial adapter: 1 ms fixed plus up to 3 ms jitter per delivery.
  c.stage_link.latency = std::chrono::milliseconds(1);
  c.stage_link.latency_jitter = std::chrono::milliseconds(3);
  c.module_link.latency = std::chrono::microseconds(500);
  c.module_link.latency_jitter = std::chrono::milliseconds(2);
  c.storage_dir = fresh_dir(name) / "sd";
  return c;
}

struct SimRigFixture {
  SimRigFixture(const std::string& name, sim::SimRigConfig config) {
    rig::set_time_mode(rig::TimeMode::kVirtual);
    loop = std::make_unique<rig::EventLoop>();
    rig = std::make_unique<sim::SimRig>(*loop, std::move(config));
    (void)name;
  }
  ~SimRigFixture() {
    rig.reset();
    loop.reset();
  }
  RunCapture record(const seq::Campaign& campaign, std::size_t run = 0,
                    const RecorderOptions& options = {}) {
    return record_run(*loop, rig->table(), rig->module(), campaign, run, campaign.runs.at(run).name,
                      options);
  }
  std::unique_ptr<rig::EventLoop> loop;
  std::unique_ptr<sim::SimRig> rig;
};

/// One run: rest, `phase`, rest until `record_s`.
inline seq::Campaign one_run_campaign(const std::string& name, seq::Phase phase,
                                      double rest_before_s, double record_s) {
  seq::Campaign c;
  c.metadata.name = name;
  seq::Run run;
  run.name = name;
  run.record_length_s = record_s;
  run.phases = {seq::Phase::rest(rest_before_s), phase, seq::Phase::rest_until_end()};
  c.runs.push_back(run);
  return c;
}

}  // namespace imurig::campaign::testing
