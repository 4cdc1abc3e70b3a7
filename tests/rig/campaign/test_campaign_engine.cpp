// The campaign engine on the simulated rig, virtual time (docs/campaign.md).
#include <gtest/gtest.h>

#include <algorithm>
#include <map>
#include <sstream>
#include <string>
#include <vector>

#include <fmt/format.h>

#include "db/metric_rows.hpp"
#include "sequences/timeline.hpp"
#include "tests/rig/campaign/campaign_test_support.hpp"

namespace imurig::campaign {
namespace {

using testing::kThreeShortRuns;
using testing::read_text;
using testing::run_sim_campaign;
using testing::shipped;

std::size_t analyses_expected() {
  return est::estimator_names().size() * 2;
}

TEST(CampaignEngine, SmokeCampaignCompletesWithEveryStageStored) {
  const std::string text = read_text(shipped("smoke.toml"));
  auto r = run_sim_campaign("engine_smoke", text);
  EXPECT_EQ(r.outcome.status, db::CampaignStatus::kComplete)
      << r.outcome.reason << testing::describe_runs(*r.store, r.outcome.campaign);
  EXPECT_EQ(r.outcome.runs_complete, 1);
  const auto runs = r.store->runs_of_campaign(r.outcome.campaign);
  ASSERT_EQ(runs.size(), 1u);
  EXPECT_EQ(runs[0].status, db::RunStatus::kComplete);
  EXPECT_FALSE(runs[0].devices.module_serial.empty());
  const auto rec = r.store->load_recording(runs[0].id);
  ASSERT_TRUE(rec);
  EXPECT_GT(rec->bytes.size(), 30'000u);
  ASSERT_TRUE(r.store->load_rig_log(runs[0].id));
  const auto truth = r.store->load_truth(runs[0].id);
  ASSERT_TRUE(truth);
  EXPECT_EQ(truth->method, "readback-fit");
  EXPECT_TRUE(truth->flags.empty());
  EXPECT_EQ(r.store->load_analyses(runs[0].id).size(), analyses_expected());
  EXPECT_TRUE(r.store->check_invariants().empty());
  EXPECT_EQ(r.store->database().integrity_check(), std::vector<std::string>{"ok"});
}

TEST(CampaignEngine, Table4OnThePaperProfileMeetsTheFoundationBounds) {
  const std::string text = read_text(shipped("table4.toml"));
  auto r = run_sim_campaign("engine_table4", text);
  ASSERT_EQ(r.outcome.status, db::CampaignStatus::kComplete)
      << r.outcome.reason << testing::describe_runs(*r.store, r.outcome.campaign);
  EXPECT_EQ(r.outcome.runs_complete, 5);
  const auto runs = r.store->runs_of_campaign(r.outcome.campaign);
  ASSERT_EQ(runs.size(), 5u);
  for (const auto& run : runs) {
    ASSERT_EQ(run.status, db::RunStatus::kComplete) << run.name;
    // Bit-exact: the store verified the module's CRC on the way in and checks it on the way out.
    const auto rec = r.store->load_recording(run.id);
    ASSERT_TRUE(rec);
    const auto analyses = r.store->load_analyses(run.id);
    ASSERT_EQ(analyses.size(), analyses_expected()) << run.name;
    // The foundation issue's bound on the paper profile: the best estimator's heading and
    // inclination RMSE during the motion within 0.5°, scored here against the reconstructed truth.
    double best_heading = 1e9, best_inclination = 1e9;
    for (const auto& a : analyses) {
      const est::RunMetrics m = db::run_metrics_from_rows(a.metrics);
      best_heading = std::min(best_heading, m.heading_error_motion_rmse_deg);
      best_inclination = std::min(best_inclination, m.inclination_error_motion_rmse_deg);
    }
    EXPECT_LE(best_heading, 0.5) << run.name;
    EXPECT_LE(best_inclination, 0.5) << run.name;
  }
  EXPECT_TRUE(r.store->check_invariants().empty());
}

// Everything a seeded campaign stores, apart from wall-clock fields.
std::vector<std::string> contents(db::Store& s, db::CampaignId c) {
  std::vector<std::string> out;
  const auto camp = s.campaign(c);
  out.push_back(camp->uuid + camp->sequence_sha256);
  for (const auto& run : s.runs_of_campaign(c)) {
    out.push_back(run.uuid + " " + std::string(db::to_string(run.status)) + run.exit_reason);
    const auto rec = s.load_recording(run.id);
    out.push_back(std::to_string(rec->crc32) + " " + std::to_string(rec->size_bytes));
    const auto truth = s.load_truth(run.id);
    out.push_back(truth->summary.dump());
    for (const auto& a : s.load_analyses(run.id)) {
      std::string line = a.estimator + a.init_mode + a.params_fingerprint;
      for (const auto& m : a.metrics) line += " " + m.name + "=" + fmt::format("{}", m.value);
      out.push_back(line);
    }
  }
  return out;
}

TEST(CampaignEngine, TheSameSeedGivesTheSameDatabase) {
  const std::string text = read_text(shipped("smoke.toml"));
  campaign::SimSessionConfig sim;
  sim.seed = 42;
  sim.module_clock_ppm = 30.0;
  sim.host_jitter = true;
  auto a = run_sim_campaign("engine_det_a", text, sim);
  auto b = run_sim_campaign("engine_det_b", text, sim);
  ASSERT_EQ(a.outcome.status, db::CampaignStatus::kComplete);
  EXPECT_EQ(contents(*a.store, a.outcome.campaign), contents(*b.store, b.outcome.campaign));
  sim.seed = 43;
  auto c = run_sim_campaign("engine_det_c", text, sim);
  EXPECT_NE(contents(*a.store, a.outcome.campaign), contents(*c.store, c.outcome.campaign));
}

TEST(CampaignEngine, AStallIsRetriedAndTheCampaignCompletes) {
  campaign::SimSessionConfig sim;
  sim.faults = parse_sim_faults("stall:3");
  auto r = run_sim_campaign("engine_stall", kThreeShortRuns, sim);
  EXPECT_EQ(r.faults_fired, 1);
  EXPECT_EQ(r.outcome.status, db::CampaignStatus::kComplete)
      << r.outcome.reason << testing::describe_runs(*r.store, r.outcome.campaign);
  EXPECT_EQ(r.outcome.runs_complete, 3);
  EXPECT_EQ(r.outcome.runs_failed, 1);
  const auto runs = r.store->runs_of_campaign(r.outcome.campaign);
  ASSERT_EQ(runs.size(), 4u);  // run 3 twice
  EXPECT_EQ(runs[2].campaign_run_number, 3);
  EXPECT_EQ(runs[2].status, db::RunStatus::kFailed);
  EXPECT_NE(runs[2].exit_reason.find("stall"), std::string::npos) << runs[2].exit_reason;
  EXPECT_EQ(runs[3].attempt, 2);
  EXPECT_EQ(runs[3].status, db::RunStatus::kComplete);
  // The failed attempt's recording was kept, with a truth that says what went wrong.
  const auto truth = r.store->load_truth(runs[2].id);
  ASSERT_TRUE(truth);
  EXPECT_NE(std::find(truth->flags.begin(), truth->flags.end(), "readback_deviation"),
            truth->flags.end());
  EXPECT_TRUE(r.store->check_invariants().empty());
}

TEST(CampaignEngine, ALinkLossDuringTheDownloadResumesBitExact) {
  campaign::SimSessionConfig sim;
  sim.faults = parse_sim_faults("link-loss:2");
  auto r = run_sim_campaign("engine_linkloss", kThreeShortRuns, sim);
  EXPECT_EQ(r.faults_fired, 1);
  EXPECT_EQ(r.outcome.status, db::CampaignStatus::kComplete)
      << r.outcome.reason << testing::describe_runs(*r.store, r.outcome.campaign);
  const auto runs = r.store->runs_of_campaign(r.outcome.campaign);
  ASSERT_EQ(runs.size(), 3u);  // nothing retried: the download resumed
  for (const auto& run : runs) EXPECT_EQ(run.status, db::RunStatus::kComplete);
  EXPECT_TRUE(r.store->check_invariants().empty());
}

TEST(CampaignEngine, AModuleResetFailsTheRunWithItsReasonThenItIsRetried) {
  campaign::SimSessionConfig sim;
  sim.faults = parse_sim_faults("module-reset:1");
  auto r = run_sim_campaign("engine_reset", kThreeShortRuns, sim);
  EXPECT_EQ(r.faults_fired, 1);
  EXPECT_EQ(r.outcome.status, db::CampaignStatus::kComplete)
      << r.outcome.reason << testing::describe_runs(*r.store, r.outcome.campaign);
  const auto runs = r.store->runs_of_campaign(r.outcome.campaign);
  ASSERT_EQ(runs.size(), 4u);
  EXPECT_EQ(runs[0].status, db::RunStatus::kFailed);
  EXPECT_FALSE(runs[0].exit_reason.empty());
  EXPECT_EQ(runs[1].campaign_run_number, 1);
  EXPECT_EQ(runs[1].status, db::RunStatus::kComplete);
  EXPECT_TRUE(r.store->check_invariants().empty());
}

TEST(CampaignEngine, ASequenceThatFailsValidationIsRefusedBeforeAnythingMoves) {
  const std::string text = R"(format = 1
name = "too-fast"
[[runs]]
name = "fast"
record_length_s = 30
phases = [{ kind = "rest", duration_s = 5 }, { kind = "rotate", rate_dps = 900, revolutions = 2 }]
)";
  try {
    run_sim_campaign("engine_invalid", text);
    FAIL() << "expected an EngineError";
  } catch (const EngineError& e) {
    EXPECT_NE(std::string(e.what()).find("900"), std::string::npos) << e.what();
    EXPECT_NE(std::string(e.what()).find("engine_invalid.toml"), std::string::npos) << e.what();
  }
}

// The phase lines of `rig run` (ConsoleProgress): a revolutions phase has no duration of its
// own in its motion segment, yet it prints (and counts down) the time its ramps and cruise take
// at the table's acceleration, the same time the campaign's ETA (sequences/timeline.hpp) counts.
struct PhaseEvents final : EngineSubscriber {
  std::vector<double> durations_s;
  void on_event(const EngineEvent& e) override {
    if (e.kind == EngineEvent::Kind::kPhase)
      durations_s.push_back(e.detail.value("duration_s", -1.0));
  }
};

TEST(PhaseProgress, RevolutionPhasesPrintTheirDurationFromTheTableProfile) {
  const std::string text = R"(format = 1
name = "phase-lines"
[defaults]
record_length_s = 40
rest_before_s = 10
[[runs]]
name = "a-90"
rate_dps = 90
revolutions = 2
)";
  const auto dir = std::filesystem::path(::testing::TempDir()) / "imurig_phase_progress";
  std::filesystem::remove_all(dir);
  std::filesystem::create_directories(dir);
  SimSessionConfig sim;
  sim.storage_dir = dir / "sd";
  db::Store store(dir / "rig.db");
  SimSession session(sim);
  EngineConfig config = session.engine_config();
  config.analysis = testing::fast_analysis();
  auto engine = session.make_engine(store, config);
  std::ostringstream console;
  ConsoleProgress progress(console, false);
  PhaseEvents phases;
  engine->subscribe(progress);
  engine->subscribe(phases);
  const seq::Campaign campaign = seq::parse_campaign_string(text, "phase-lines.toml");
  const CampaignOutcome out = engine->run(campaign, text, "phase-lines.toml");
  ASSERT_EQ(out.status, db::CampaignStatus::kComplete) << out.reason;

  const seq::RunTiming timing = seq::build_run_timing(campaign, 0);
  ASSERT_EQ(phases.durations_s.size(), timing.phases.size());
  for (std::size_t i = 0; i < timing.phases.size(); ++i) {
    EXPECT_EQ(phases.durations_s[i], timing.phases[i].duration_s()) << "phase " << i + 1;
  }
  // 2 revolutions at 90 °/s with ramps at 180 °/s²: 720° / 90 °/s + one ramp of 0.5 s.
  const seq::PhaseTiming& turn = timing.phases.at(1);
  EXPECT_EQ(turn.kind, seq::Phase::Kind::kRotateRevolutions);
  EXPECT_NEAR(turn.duration_s(), 8.5, 1e-9);
  const std::string line = "phase 2/" + std::to_string(timing.phases.size()) +
                           " rotate 90 °/s × 2 rev (" + seq::format_duration(turn.duration_s()) +
                           ")";
  EXPECT_NE(console.str().find(line), std::string::npos) << console.str();
  EXPECT_EQ(console.str().find("(0.0 s)"), std::string::npos) << console.str();
  std::filesystem::remove_all(dir);
}

}  // namespace
}  // namespace imurig::campaign
