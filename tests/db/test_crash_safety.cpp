// Crash safety (db/README.md, "Crash points"; docs/development.md, "Test policy"): for every named
// crash point of every stage, a forked child runs the stage with IMURIG_CRASH_AT set and is
// SIGKILLed there; the parent then opens the database and checks that it is sound (integrity_check,
// foreign keys, every store invariant), that the stage is either wholly there (after_commit) or
// wholly absent (every earlier point), that the run's status says exactly that, and that the stage
// can be redone.
#include <gtest/gtest.h>
#include <signal.h>
#include <stdlib.h>
#include <sys/wait.h>
#include <unistd.h>

#include <functional>
#include <map>
#include <string>

#include "db/crash_point.hpp"
#include "db/store.hpp"
#include "firmware-protocol/crc32.hpp"
#include "tests/db/db_test_support.hpp"

namespace imurig::db {
namespace {

using test::count_rows;

// What the database holds at the start of every scenario: one campaign, three pending runs;
// run 1 taken as far as the stage under test needs.
enum class Setup { kEmpty, kCampaign, kRunning, kRecorded, kRecordedWithTruth, kAnalysed, kFailed };

struct Scenario {
  Setup setup;
  std::function<void(Store&)> stage;
  // `committed`: the stage must be fully visible; otherwise not at all.
  std::function<void(Store&, bool committed)> expect;
};

constexpr RunId kRun = 1;
const auto kRecording = test::recording_bytes(300'000, 17);
const auto kTruth = test::truth_series(2000);
const auto kEstimates = test::estimate_series(2000);
constexpr std::size_t kMetrics = 40;

void set_up(Store& s, Setup setup) {
  if (setup == Setup::kEmpty) return;
  s.create_campaign(test::sample_campaign(), test::sample_runs(3));
  if (setup == Setup::kCampaign) return;
  s.mark_run_started(kRun, test::sample_devices());
  if (setup == Setup::kFailed) {
    s.mark_run_failed(kRun, "turntable stall");
    return;
  }
  if (setup == Setup::kRunning) return;
  s.store_recording(kRun, NewRecording{.bytes = kRecording});
  if (setup == Setup::kRecorded) return;
  s.store_truth(kRun, NewTruth{.method = "simulation", .series = kTruth, .program_version = "v"});
  if (setup == Setup::kRecordedWithTruth) return;
  s.store_analysis(kRun, test::sample_analysis("eskf", "paper", kMetrics));
}

RunStatus status(Store& s) {
  return s.run(kRun)->status;
}

const std::map<std::string, Scenario>& scenarios() {
  static const std::map<std::string, Scenario> m = {
      {"create_campaign",
       {Setup::kEmpty,
        [](Store& s) { s.create_campaign(test::sample_campaign(), test::sample_runs(3)); },
        [](Store& s, bool done) {
          EXPECT_EQ(count_rows(s.database(), "SELECT count(*) FROM campaigns"), done ? 1 : 0);
          EXPECT_EQ(count_rows(s.database(), "SELECT count(*) FROM runs"), done ? 3 : 0);
        }}},
      {"set_campaign_status",
       {Setup::kCampaign,
        [](Store& s) { s.set_campaign_status(1, CampaignStatus::kPaused, "Ctrl+C"); },
        [](Store& s, bool done) {
          EXPECT_EQ(s.campaign(1)->status,
                    done ? CampaignStatus::kPaused : CampaignStatus::kRunning);
        }}},
      {"add_run",
       {Setup::kCampaign, [](Store& s) { s.add_run(1, test::sample_runs(1)[0]); },
        [](Store& s, bool done) { EXPECT_EQ(s.runs_of_campaign(1).size(), done ? 4u : 3u); }}},
      {"add_attempt",
       {Setup::kFailed, [](Store& s) { s.add_attempt(kRun); },
        [](Store& s, bool done) {
          EXPECT_EQ(s.runs_of_campaign(1).size(), done ? 4u : 3u);
          EXPECT_EQ(s.first_incomplete_run(1)->attempt, done ? 2 : 1);
        }}},
      {"mark_run_started",
       {Setup::kCampaign, [](Store& s) { s.mark_run_started(kRun, test::sample_devices()); },
        [](Store& s, bool done) {
          const auto r = s.run(kRun);
          EXPECT_EQ(r->status, done ? RunStatus::kRunning : RunStatus::kPending);
          EXPECT_EQ(r->devices.module_serial, done ? "M-0042" : "");
        }}},
      {"store_recording",
       {Setup::kRunning, [](Store& s) { s.store_recording(kRun, {.bytes = kRecording}); },
        [](Store& s, bool done) {
          // recorded ⇔ the recording row exists with the right bytes and CRC.
          EXPECT_EQ(status(s), done ? RunStatus::kRecorded : RunStatus::kRunning);
          const auto rec = s.load_recording(kRun);
          ASSERT_EQ(rec.has_value(), done);
          if (done) {
            EXPECT_EQ(rec->bytes, kRecording);
            EXPECT_EQ(rec->crc32, fw::crc32(kRecording));
          }
        }}},
      {"store_truth",
       {Setup::kRecorded,
        [](Store& s) {
          s.store_truth(kRun, {.method = "simulation", .series = kTruth, .program_version = "v"});
        },
        [](Store& s, bool done) {
          EXPECT_EQ(status(s), RunStatus::kRecorded);
          const auto t = s.load_truth(kRun);
          ASSERT_EQ(t.has_value(), done);
          if (done) {
            EXPECT_EQ(t->series.size(), kTruth.size());
          }
        }}},
      {"store_calibration",
       {Setup::kRecorded,
        [](Store& s) {
          s.store_calibration(kRun, {.kind = "mag_hard_iron",
                                     .value = {{"offset_uT", {1.0, 2.0, 0.0}}},
                                     .program_version = "v"});
        },
        [](Store& s, bool done) { EXPECT_EQ(s.load_calibrations(kRun).size(), done ? 1u : 0u); }}},
      {"store_noise_model",
       {Setup::kRecorded,
        [](Store& s) {
          s.store_noise_model(kRun,
                              {.sensor = "gyr", .model = {{"arw", 0.1}}, .program_version = "v"});
        },
        [](Store& s, bool done) {
          EXPECT_EQ(status(s), done ? RunStatus::kAnalysed : RunStatus::kRecorded);
          EXPECT_EQ(s.load_noise_models(kRun).size(), done ? 1u : 0u);
        }}},
      {"store_analysis",
       {Setup::kRecordedWithTruth,
        [](Store& s) {
          NewAnalysis a = test::sample_analysis("eskf", "aligned", kMetrics, kEstimates);
          a.truth_id = 1;
          s.store_analysis(kRun, a);
        },
        [](Store& s, bool done) {
          // analysed ⇔ the analysis with all its metrics and its estimates is there.
          EXPECT_EQ(status(s), done ? RunStatus::kAnalysed : RunStatus::kRecorded);
          const auto analyses = s.load_analyses(kRun);
          ASSERT_EQ(analyses.size(), done ? 1u : 0u);
          if (done) {
            EXPECT_EQ(analyses[0].metrics.size(), kMetrics);
            EXPECT_EQ(s.load_estimates(analyses[0].id)->size(), kEstimates.size());
          }
          EXPECT_EQ(count_rows(s.database(), "SELECT count(*) FROM metrics"),
                    done ? static_cast<std::int64_t>(kMetrics) : 0);
        }}},
      {"mark_run_complete",
       {Setup::kAnalysed, [](Store& s) { s.mark_run_complete(kRun); },
        [](Store& s, bool done) {
          EXPECT_EQ(status(s), done ? RunStatus::kComplete : RunStatus::kAnalysed);
          // Resume never counts the run done before the commit.
          EXPECT_EQ(s.first_incomplete_run(1)->campaign_run_number, done ? 2 : 1);
        }}},
      {"mark_run_failed",
       {Setup::kRunning, [](Store& s) { s.mark_run_failed(kRun, "module reset"); },
        [](Store& s, bool done) {
          const auto r = s.run(kRun);
          EXPECT_EQ(r->status, done ? RunStatus::kFailed : RunStatus::kRunning);
          EXPECT_EQ(r->exit_reason, done ? "module reset" : "");
        }}},
      {"mark_run_interrupted",
       {Setup::kRunning, [](Store& s) { s.mark_run_interrupted(kRun, "Ctrl+C"); },
        [](Store& s, bool done) {
          EXPECT_EQ(status(s), done ? RunStatus::kInterrupted : RunStatus::kRunning);
        }}},
      {"mark_run_skipped",
       {Setup::kFailed, [](Store& s) { s.mark_run_skipped(kRun, "max attempts"); },
        [](Store& s, bool done) {
          EXPECT_EQ(status(s), done ? RunStatus::kSkipped : RunStatus::kFailed);
          EXPECT_EQ(s.first_incomplete_run(1)->campaign_run_number, done ? 2 : 1);
        }}},
      {"record_event",
       {Setup::kRunning,
        [](Store& s) {
          s.record_event({.campaign_id = 1, .run_id = kRun, .kind = "fault", .reason = "stall"});
        },
        [](Store& s, bool done) {
          EXPECT_EQ(
              count_rows(s.database(), "SELECT count(*) FROM run_events WHERE kind = 'fault'"),
              done ? 1 : 0);
        }}},
  };
  return m;
}

// "db.store_recording.after_insert" → "store_recording".
std::string stage_of(const std::string& point) {
  const auto first = point.find('.');
  const auto second = point.find('.', first + 1);
  return point.substr(first + 1, second - first - 1);
}

// Runs `body` in a forked child with IMURIG_CRASH_AT=`crash_at`; returns the wait status.
int run_in_child(const std::string& crash_at, const std::function<void()>& body) {
  const pid_t pid = fork();
  if (pid == 0) {
    setenv(kCrashAtVariable, crash_at.c_str(), 1);
    try {
      body();
    } catch (...) {
      _exit(3);
    }
    _exit(0);  // the crash point was not reached
  }
  int wstatus = 0;
  waitpid(pid, &wstatus, 0);
  return wstatus;
}

class CrashPoint : public ::testing::TestWithParam<std::string> {};

TEST_P(CrashPoint, KillLeavesAConsistentDatabaseAndATrueStatus) {
  const std::string crash_at = GetParam();
  const std::string name = crash_at.substr(0, crash_at.find(':'));
  const Scenario& sc = scenarios().at(stage_of(name));
  test::TempDir dir;
  const auto path = dir.file("rig.db");
  {
    Store s(path, test::test_options());
    set_up(s, sc.setup);
  }  // closed before fork(): an SQLite connection must not cross a fork

  const int wstatus = run_in_child(crash_at, [&] {
    Store s(path, test::test_options());
    sc.stage(s);
  });
  ASSERT_TRUE(WIFSIGNALED(wstatus) && WTERMSIG(wstatus) == SIGKILL)
      << crash_at << " was not hit (child exit " << WEXITSTATUS(wstatus) << ")";

  const bool committed = name.ends_with(".after_commit");
  test::expect_consistent(path);
  {
    Store s(path, test::test_options());
    sc.expect(s, committed);
    if (!committed) {
      // Nothing of the stage is left, and nothing blocks redoing it.
      sc.stage(s);
      sc.expect(s, true);
    }
  }
  test::expect_consistent(path);
}

std::vector<std::string> crash_points_to_test() {
  std::vector<std::string> points;
  for (const std::string_view p : store_crash_points()) {
    if (!p.starts_with("db.migrate.")) points.emplace_back(p);  // see test_migrations.cpp
  }
  // N-th hit: die after the 20th of the 40 metrics, and after the second of three runs.
  points.emplace_back("db.store_analysis.metric:20");
  points.emplace_back("db.create_campaign.run:2");
  return points;
}

std::string param_name(const ::testing::TestParamInfo<std::string>& info) {
  std::string n = info.param.substr(3);
  for (char& c : n) {
    if (c == '.' || c == ':') c = '_';
  }
  return n;
}

INSTANTIATE_TEST_SUITE_P(EveryStage, CrashPoint, ::testing::ValuesIn(crash_points_to_test()),
                         param_name);

TEST(CrashPoints, EveryStageHasAScenario) {
  for (const std::string_view p : store_crash_points()) {
    if (p.starts_with("db.migrate.")) continue;
    EXPECT_TRUE(scenarios().count(stage_of(std::string(p)))) << p;
  }
  EXPECT_GE(store_crash_points().size(), 50u);
}

TEST(CrashPoints, UnarmedOrOtherNamesDoNothing) {
  unsetenv(kCrashAtVariable);
  crash_point("db.store_recording.begin");
  const int wstatus = run_in_child("db.store_recording.begin:2", [] {
    crash_point("db.other");
    crash_point("db.store_recording.begin");  // first hit: not yet
    crash_point("db.store_recording.beginning");
  });
  EXPECT_TRUE(WIFEXITED(wstatus) && WEXITSTATUS(wstatus) == 0);
  const int killed = run_in_child("db.store_recording.begin:2", [] {
    crash_point("db.store_recording.begin");
    crash_point("db.store_recording.begin");
  });
  EXPECT_TRUE(WIFSIGNALED(killed) && WTERMSIG(killed) == SIGKILL);
}

}  // namespace
}  // namespace imurig::db
