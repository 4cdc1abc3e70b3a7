// The engine killed (SIGKILL, no cleanup) at named crash points (docs/campaign.md, "Crash points")
// inside open transactions, mid-download, between phases and during the table's motion, on
// smoke.toml → `rig resume` (CampaignEngine::resume on a fresh simulated rig) finishes the
// campaign; no duplicate or half run is ever counted complete; the integrity check is ok every
// time.
#include <gtest/gtest.h>
#include <sys/wait.h>
#include <unistd.h>

#include <cstdlib>

#include "db/crash_point.hpp"
#include "tests/rig/campaign/campaign_test_support.hpp"

namespace imurig::campaign {
namespace {

using testing::read_text;
using testing::shipped;

class EngineCrash : public ::testing::TestWithParam<const char*> {};

TEST_P(EngineCrash, ResumeFinishesTheCampaignAndCountsEveryRunOnce) {
  const std::string crash_at = GetParam();
  std::string name = "crash_" + crash_at;
  for (char& c : name) {
    if (c == '.' || c == ':') c = '_';
  }
  const auto dir = std::filesystem::path(::testing::TempDir()) / ("imurig_" + name);
  std::filesystem::remove_all(dir);
  std::filesystem::create_directories(dir);
  const std::string text = read_text(shipped("smoke.toml"));

  std::fflush(nullptr);
  const pid_t pid = fork();
  ASSERT_GE(pid, 0);
  if (pid == 0) {
    setenv(db::kCrashAtVariable, crash_at.c_str(), 1);
    try {
      testing::run_sim_campaign(name, text, {}, /*keep_db=*/true);
    } catch (...) {
      _exit(2);
    }
    _exit(0);  // the crash point was not reached
  }
  int status = 0;
  ASSERT_EQ(waitpid(pid, &status, 0), pid);
  ASSERT_TRUE(WIFSIGNALED(status) && WTERMSIG(status) == SIGKILL)
      << crash_at << " was not hit (exit " << (WIFEXITED(status) ? WEXITSTATUS(status) : -1) << ")";

  db::Store store(dir / "rig.db");
  EXPECT_EQ(store.database().integrity_check(), std::vector<std::string>{"ok"});
  EXPECT_TRUE(store.check_invariants().empty());
  const auto campaigns = store.campaigns();
  db::CampaignId id = 0;
  if (campaigns.empty()) {
    // Killed before the campaign's creation committed: nothing to resume, run it again.
    auto again = testing::run_sim_campaign(name, text, {}, /*keep_db=*/true);
    id = again.outcome.campaign;
    again.store.reset();
  } else {
    ASSERT_EQ(campaigns.size(), 1u);
    id = campaigns[0].id;
    for (const auto& r : store.runs_of_campaign(id)) {
      // Whatever the kill left, nothing half-done is complete.
      if (r.status == db::RunStatus::kComplete) {
        EXPECT_EQ(store.load_analyses(r.id).size(), est::estimator_names().size() * 2);
      }
    }
    campaign::SimSessionConfig sim;
    sim.storage_dir = dir / "sd";
    SimSession session(sim);
    EngineConfig config = session.engine_config();
    config.analysis = testing::fast_analysis();
    auto engine = session.make_engine(store, config);
    const CampaignOutcome out = engine->resume(id);
    EXPECT_EQ(out.status, db::CampaignStatus::kComplete)
        << out.reason << testing::describe_runs(store, id);
  }
  db::Store after(dir / "rig.db");
  EXPECT_EQ(after.database().integrity_check(), std::vector<std::string>{"ok"});
  EXPECT_TRUE(after.check_invariants().empty());
  const auto runs = after.runs_of_campaign(id);
  int complete = 0;
  for (const auto& r : runs) {
    if (r.status == db::RunStatus::kComplete) {
      ++complete;
      EXPECT_EQ(after.load_analyses(r.id).size(), est::estimator_names().size() * 2);
      EXPECT_TRUE(after.load_truth(r.id));
      EXPECT_TRUE(after.load_recording(r.id));
    }
  }
  EXPECT_EQ(complete, 1) << testing::describe_runs(after, id);
  EXPECT_EQ(after.campaign(id)->status, db::CampaignStatus::kComplete);
}

// Inside open transactions, mid-download, between phases, during the table's motion, and between
// the stages: 28 points.
INSTANTIATE_TEST_SUITE_P(
    NamedPoints, EngineCrash,
    ::testing::Values(
        "db.create_campaign.begin", "db.create_campaign.run:1", "db.create_campaign.after_commit",
        "engine.run.before_start", "db.mark_run_started.begin", "db.mark_run_started.before_commit",
        "engine.run.started", "engine.phase.start:1", "engine.phase.start:2",
        "engine.phase.start:3", "engine.motion.readback:1", "engine.motion.readback:200",
        "engine.download.progress:1", "engine.download.progress:3", "engine.run.downloaded",
        "db.store_recording.begin", "db.store_recording.after_insert",
        "db.store_recording.before_commit", "engine.run.recording_stored",
        "db.store_truth.before_commit", "engine.run.truth_stored",
        "db.store_calibration.before_commit", "db.store_analysis.metric:7",
        "db.store_analysis.before_commit:3", "db.store_analysis.after_commit:10",
        "engine.run.analysed", "db.mark_run_complete.before_commit", "engine.run.complete"),
    [](const ::testing::TestParamInfo<const char*>& p) {
      std::string n = p.param;
      for (char& c : n) {
        if (c == '.' || c == ':') c = '_';
      }
      return n;
    });

}  // namespace
}  // namespace imurig::campaign
