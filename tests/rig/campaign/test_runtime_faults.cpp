// Run-time faults leave a trace and end in states that can be resumed (docs/robustness.md,
// "Run-time faults and implausible samples"): every injected fault writes an event row, a link
// fault the client recovers from writes one too, the `stop` failure policy stops (not fails) the
// campaign and `rig resume` retries the run it stopped at, and a loaded host cannot turn
// simulated time into device timeouts.
#include <gtest/gtest.h>

#include <chrono>
#include <thread>

#include "tests/rig/campaign/campaign_test_support.hpp"
#include "tests/support/rig_cli.hpp"

namespace imurig::campaign {
namespace {

using testing::kThreeShortRuns;

int count_event_rows(db::Store& store, db::CampaignId campaign, const std::string& kind,
                     const std::string& fault = "") {
  int n = 0;
  for (const db::EventRecord& e : store.events_of_campaign(campaign)) {
    if (e.kind != kind) continue;
    if (!fault.empty() && e.details.value("fault", std::string()) != fault) continue;
    ++n;
  }
  return n;
}

class InjectedFaultEvents : public ::testing::TestWithParam<std::string> {};

TEST_P(InjectedFaultEvents, EveryInjectedFaultFiresAndWritesAnEventRow) {
  const std::string fault = GetParam();
  SimSessionConfig sim;
  const std::string spec = fault + (fault == "link-loss" ? ":2" : ":1");
  sim.faults = parse_sim_faults(spec);
  auto r = testing::run_sim_campaign("runtime_fault_" + fault, kThreeShortRuns, sim);
  EXPECT_EQ(r.faults_fired, 1) << spec;
  EXPECT_EQ(r.faults_injected, 1) << spec << ": the fault must really happen";
  EXPECT_EQ(count_event_rows(*r.store, r.outcome.campaign, "injected_fault", fault), 1)
      << spec << testing::describe_runs(*r.store, r.outcome.campaign);
  for (const db::EventRecord& e : r.store->events_of_campaign(r.outcome.campaign)) {
    if (e.kind != "injected_fault") continue;
    EXPECT_TRUE(e.run_id.has_value());
    EXPECT_TRUE(e.rig_time_ns.has_value());
    EXPECT_NE(e.reason.find(spec), std::string::npos) << e.reason;
  }
  EXPECT_EQ(r.outcome.status, db::CampaignStatus::kComplete) << r.outcome.reason;
  EXPECT_TRUE(r.store->check_invariants().empty());
}

INSTANTIATE_TEST_SUITE_P(AllKinds, InjectedFaultEvents,
                         ::testing::Values("stall", "link-loss", "module-reset", "disconnect"),
                         [](const ::testing::TestParamInfo<std::string>& p) {
                           std::string s = p.param;
                           for (char& c : s) c = c == '-' ? '_' : c;
                           return s;
                         });

TEST(RuntimeFaults, ALinkLossTheDownloadRidesOutIsRecordedAsRecovered) {
  SimSessionConfig sim;
  sim.faults = parse_sim_faults("link-loss:2");
  auto r = testing::run_sim_campaign("runtime_linkloss_recovered", kThreeShortRuns, sim);
  ASSERT_EQ(r.outcome.status, db::CampaignStatus::kComplete) << r.outcome.reason;
  int recovered = 0;
  for (const db::EventRecord& e : r.store->events_of_campaign(r.outcome.campaign)) {
    if (e.kind != "recovered") continue;
    ++recovered;
    EXPECT_GT(e.details.value("retries", 0) + e.details.value("frames_rejected", 0), 0);
  }
  EXPECT_GE(recovered, 1);
}

constexpr const char* kStopPolicy = R"(format = 1
name = "stop-policy"
[on_failure]
action = "stop"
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
)";

TEST(RuntimeFaults, TheStopPolicyStopsTheCampaignAndResumeRetriesTheRun) {
  const std::filesystem::path dir = ::imurig::test::fresh_scratch_dir("imurig_runtime_stop_policy");
  db::Store store(dir / "rig.db");
  SimSessionConfig sim;
  sim.storage_dir = dir / "sd";
  sim.faults = parse_sim_faults("stall:2");
  SimSession session(sim);
  EngineConfig config = session.engine_config();
  config.analysis = testing::fast_analysis();
  auto engine = session.make_engine(store, config);
  const CampaignOutcome first =
      engine->run(seq::parse_campaign_string(kStopPolicy, "stop.toml"), kStopPolicy, "stop.toml");
  EXPECT_EQ(first.status, db::CampaignStatus::kStopped) << first.reason;
  EXPECT_NE(first.reason.find("failure policy: stop"), std::string::npos) << first.reason;
  EXPECT_EQ(store.campaign(first.campaign)->status, db::CampaignStatus::kStopped);

  const CampaignOutcome resumed = engine->resume(first.campaign);
  EXPECT_EQ(resumed.status, db::CampaignStatus::kComplete) << resumed.reason;
  const auto runs = store.runs_of_campaign(first.campaign);
  ASSERT_EQ(runs.size(), 3u) << testing::describe_runs(store, first.campaign);
  EXPECT_EQ(runs[1].status, db::RunStatus::kFailed);
  EXPECT_EQ(runs[2].campaign_run_number, 2);
  EXPECT_EQ(runs[2].attempt, 2);
  EXPECT_EQ(runs[2].status, db::RunStatus::kComplete);
  EXPECT_TRUE(store.check_invariants().empty());
}

// Burns wall time in the engine's own handlers, as a loaded host does to the process.
class SlowHost final : public EngineSubscriber {
 public:
  void on_event(const EngineEvent& e) override {
    if (e.kind == EngineEvent::Kind::kSamples) {
      std::this_thread::sleep_for(std::chrono::milliseconds(30));
    }
  }
};

// At --time-scale 100 a 30 ms stall of the host is 3 s of scaled wall time, far beyond the
// stage's 200 ms reply timeout; on paced virtual time it is no time at all.
TEST(RuntimeFaults, ALoadedHostDoesNotTurnIntoDeviceTimeoutsAtTimeScale100) {
  const std::filesystem::path dir = ::imurig::test::fresh_scratch_dir("imurig_runtime_loaded");
  db::Store store(dir / "rig.db");
  SimSessionConfig sim;
  sim.storage_dir = dir / "sd";
  sim.time_scale = 100.0;
  SimSession session(sim);
  EngineConfig config = session.engine_config();
  config.analysis = testing::fast_analysis();
  auto engine = session.make_engine(store, config);
  SlowHost slow;
  engine->subscribe(slow);
  const std::string text = testing::read_text(testing::shipped("smoke.toml"));
  const CampaignOutcome out =
      engine->run(seq::parse_campaign_string(text, "smoke.toml"), text, "smoke.toml");
  EXPECT_EQ(out.status, db::CampaignStatus::kComplete) << out.reason;
  EXPECT_EQ(count_event_rows(store, out.campaign, "fault"), 0)
      << testing::describe_runs(store, out.campaign);
  const auto runs = store.runs_of_campaign(out.campaign);
  ASSERT_EQ(runs.size(), 1u) << testing::describe_runs(store, out.campaign);
  EXPECT_EQ(runs[0].status, db::RunStatus::kComplete);
}

}  // namespace
}  // namespace imurig::campaign
