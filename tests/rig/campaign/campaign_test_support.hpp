// Campaigns on the simulated rig for the engine's tests.
#pragma once

#include <gtest/gtest.h>

#include <filesystem>
#include <fstream>
#include <memory>
#include <sstream>
#include <string>

#include "db/store.hpp"
#include "rig/campaign/sim_session.hpp"
#include "sequences/sequence_parser.hpp"
#include "tests/rig/campaign/sim_rig_fixture.hpp"

namespace imurig::campaign::testing {

inline std::string read_text(const std::filesystem::path& p) {
  std::ifstream in(p);
  std::stringstream s;
  s << in.rdbuf();
  return s.str();
}

inline std::filesystem::path shipped(const std::string& name) {
  return seq::shipped_sequences_dir() / name;
}

/// Three short runs (smoke-sized), retry twice then skip.
inline constexpr const char* kThreeShortRuns = R"(format = 1
name = "three-short"
[on_failure]
action = "retry"
retries = 2
then = "skip"
[defaults]
record_length_s = 40
rest_before_s = 10
[[runs]]
name = "a-90"
rate_dps = 90
revolutions = 2
[[runs]]
name = "b-180"
rate_dps = 180
revolutions = 4
[[runs]]
name = "c-270"
rate_dps = 270
revolutions = 6
)";

/// Every attempt, one line each, for assertion messages.
inline std::string describe_runs(db::Store& store, db::CampaignId campaign) {
  std::string out;
  for (const auto& run : store.runs_of_campaign(campaign)) {
    out += "\n  run " + std::to_string(run.campaign_run_number) + " attempt " +
           std::to_string(run.attempt) + " " + run.name + ": " +
           std::string(db::to_string(run.status)) + " " + run.exit_reason;
  }
  return out;
}

struct CampaignRun {
  std::unique_ptr<db::Store> store;
  CampaignOutcome outcome;
  int faults_fired = 0;
  int faults_injected = 0;  // faults that actually happened
};

inline analysis::StoredRunOptions fast_analysis() {
  analysis::StoredRunOptions o;
  o.pipeline.threads = 1;
  return o;
}

/// Runs `text` on a fresh simulated rig into `db` (created fresh unless `keep_db`).
inline CampaignRun run_sim_campaign(const std::string& name, const std::string& text,
                                    SimSessionConfig sim = {}, bool keep_db = false) {
  const auto dir = std::filesystem::path(::testing::TempDir()) / ("imurig_" + name);
  if (!keep_db) {
    std::filesystem::remove_all(dir);
    std::filesystem::create_directories(dir);
  }
  sim.storage_dir = dir / "sd";
  CampaignRun out;
  out.store = std::make_unique<db::Store>(dir / "rig.db");
  SimSession session(sim);
  EngineConfig config = session.engine_config();
  config.analysis = fast_analysis();
  auto engine = session.make_engine(*out.store, config);
  const seq::Campaign campaign = seq::parse_campaign_string(text, name + ".toml");
  out.outcome = engine->run(campaign, text, name + ".toml");
  out.faults_fired = session.faults().fired();
  out.faults_injected = session.faults().injected();
  return out;
}

}  // namespace imurig::campaign::testing
