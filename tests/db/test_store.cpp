// The store as the engine uses it: a run's life from pending to complete, retries and resume,
// the refusals that keep the database truthful, the views, and reproducible ids.
#include <gtest/gtest.h>

#include <fmt/format.h>

#include <cstring>
#include <functional>
#include <set>

#include "db/sha256.hpp"
#include "db/store.hpp"
#include "db/uuid.hpp"
#include "firmware-protocol/crc32.hpp"
#include "firmware-protocol/crc32c.hpp"
#include "tests/db/db_test_support.hpp"

namespace imurig::db {
namespace {

using test::count_rows;
using test::TempDir;

std::string store_error(const std::function<void()>& f) {
  try {
    f();
  } catch (const StoreError& e) {
    return e.what();
  }
  return "(no StoreError)";
}

// A run taken to `recorded`.
RunId recorded_run(Store& s, const CreatedCampaign& c, std::size_t index,
                   const std::vector<std::uint8_t>& bytes) {
  const RunId r = c.run_ids.at(index);
  s.mark_run_started(r, test::sample_devices());
  s.store_recording(r, NewRecording{.bytes = bytes, .file_name = "REC0001.BIN"});
  return r;
}

TEST(Store, RunLifecycleStoresEveryStage) {
  TempDir dir;
  const auto path = dir.file("rig.db");
  Store s(path, test::test_options());
  EXPECT_EQ(s.migration().from_version, 0);
  EXPECT_EQ(s.migration().to_version, latest_schema_version());

  const NewCampaign nc = test::sample_campaign();
  const auto c = s.create_campaign(nc, test::sample_runs(3));
  ASSERT_EQ(c.run_ids.size(), 3u);
  const auto camp = s.campaign(c.id);
  ASSERT_TRUE(camp);
  EXPECT_EQ(camp->uuid, c.uuid);
  EXPECT_TRUE(is_uuid(c.uuid));
  EXPECT_EQ(camp->sequence_sha256, sha256_hex(nc.sequence_text));
  EXPECT_EQ(camp->failure_policy, nc.failure_policy);
  EXPECT_EQ(camp->seed, 7u);
  EXPECT_EQ(camp->status, CampaignStatus::kRunning);
  EXPECT_EQ(camp->created_at.size(), 24u);  // 2025-03-14T09:26:53.590Z

  const RunId run = c.run_ids[1];
  auto r = *s.run(run);
  EXPECT_EQ(r.status, RunStatus::kPending);
  EXPECT_EQ(r.campaign_run_number, 2);
  EXPECT_EQ(r.run_number, 2);
  EXPECT_EQ(r.attempt, 1);
  EXPECT_EQ(r.name, "rate-36");
  EXPECT_EQ(r.seed, 1001u);
  EXPECT_EQ(r.plan, test::sample_runs(3)[1].plan);

  s.mark_run_started(run, test::sample_devices());
  r = *s.run(run);
  EXPECT_EQ(r.status, RunStatus::kRunning);
  EXPECT_EQ(r.devices.module_serial, "M-0042");
  EXPECT_EQ(r.devices.details, test::sample_devices().details);
  EXPECT_TRUE(r.started_at);

  const auto bytes = test::recording_bytes(1'500'000, 11);
  s.store_recording(run, NewRecording{.bytes = bytes,
                                      .format_version = 2,
                                      .file_name = "REC0002.BIN",
                                      .decode_summary = {{"gyr", 60000}},
                                      .expected_crc32c = fw::crc32c(bytes)});
  EXPECT_EQ(s.run(run)->status, RunStatus::kRecorded);
  const auto rec = s.load_recording(run);
  ASSERT_TRUE(rec);
  EXPECT_EQ(rec->bytes, bytes);  // bit-exact
  EXPECT_EQ(rec->crc32, fw::crc32(bytes));
  EXPECT_EQ(rec->size_bytes, 1'500'000);
  EXPECT_EQ(rec->format_version, 2);
  EXPECT_EQ(rec->decode_summary.at("gyr"), 60000);
  EXPECT_FALSE(rec->pruned);

  const auto series = test::truth_series(3000);
  const TruthId truth = s.store_truth(run, NewTruth{.method = "simulation",
                                                    .flags = {"readback_deviation"},
                                                    .series = series,
                                                    .max_deviation_deg = 0.01,
                                                    .program_version = "v"});
  const auto t = s.load_truth(run);
  ASSERT_TRUE(t);
  EXPECT_EQ(t->id, truth);
  EXPECT_EQ(t->sample_count, 3000);
  EXPECT_EQ(t->flags, std::vector<std::string>{"readback_deviation"});
  EXPECT_NEAR(t->max_rate_dps, 90.0, 1e-9);
  EXPECT_TRUE(t->has_gyro_bias);
  ASSERT_EQ(t->series.size(), series.size());
  EXPECT_EQ(t->series[1500].q_wb.coeffs(), series[1500].q_wb.coeffs());
  EXPECT_EQ(s.run(run)->status, RunStatus::kRecorded) << "truth does not change the status";

  s.store_calibration(run, NewCalibration{.kind = "gyro_bias",
                                          .method = "rest-mean",
                                          .value = {{"bias_rad_s", {1e-3, 2e-3, 3e-3}}},
                                          .program_version = "v"});
  ASSERT_EQ(s.load_calibrations(run).size(), 1u);
  EXPECT_EQ(s.load_calibrations(run)[0].value.at("bias_rad_s")[2], 3e-3);

  const auto estimates = test::estimate_series(3000);
  NewAnalysis a1 = test::sample_analysis("eskf", "paper", 40, estimates);
  a1.truth_id = truth;
  const AnalysisId id1 = s.store_analysis(run, a1);
  EXPECT_EQ(s.run(run)->status, RunStatus::kAnalysed);
  s.store_analysis(run, test::sample_analysis("dcf", "aligned", 40));
  EXPECT_EQ(s.run(run)->status, RunStatus::kAnalysed);
  s.mark_run_complete(run);
  r = *s.run(run);
  EXPECT_EQ(r.status, RunStatus::kComplete);
  EXPECT_TRUE(r.ended_at);

  const auto analyses = s.load_analyses(run);
  ASSERT_EQ(analyses.size(), 2u);
  EXPECT_EQ(analyses[0].id, id1);
  EXPECT_EQ(analyses[0].truth_id, truth);
  EXPECT_EQ(analyses[0].params, a1.params);
  EXPECT_EQ(analyses[0].params_fingerprint, a1.params_fingerprint);
  EXPECT_EQ(analyses[0].metrics.size(), 40u);
  EXPECT_TRUE(analyses[0].has_estimates);
  EXPECT_FALSE(analyses[1].has_estimates);
  const auto back = s.load_estimates(id1);
  ASSERT_TRUE(back);
  ASSERT_EQ(back->size(), estimates.size());
  EXPECT_EQ((*back)[42].gyro_bias, estimates[42].gyro_bias);
  EXPECT_FALSE(s.load_estimates(analyses[1].id));

  // Every status change left a 'status' event, in order.
  std::vector<std::string> to;
  for (const auto& e : s.events_of_campaign(c.id)) {
    if (e.kind == "status" && e.run_id == run) to.push_back(e.details.at("to"));
  }
  EXPECT_EQ(to, (std::vector<std::string>{"running", "recorded", "analysed", "complete"}));
  test::expect_consistent(path);
}

TEST(Store, ExpectedCrcMismatchStoresNothing) {
  TempDir dir;
  Store s(dir.file("rig.db"), test::test_options());
  const auto c = s.create_campaign(test::sample_campaign(), test::sample_runs(1));
  s.mark_run_started(c.run_ids[0], test::sample_devices());
  const auto bytes = test::recording_bytes(5000);
  const std::string msg = store_error([&] {
    s.store_recording(c.run_ids[0],
                      NewRecording{.bytes = bytes, .expected_crc32c = fw::crc32c(bytes) ^ 1u});
  });
  EXPECT_NE(msg.find("not stored"), std::string::npos) << msg;
  EXPECT_EQ(s.run(c.run_ids[0])->status, RunStatus::kRunning);
  EXPECT_FALSE(s.load_recording(c.run_ids[0]));
  test::expect_consistent(dir.file("rig.db"));
}

TEST(Store, RefusesWhatTheStatusDoesNotAllow) {
  TempDir dir;
  Store s(dir.file("rig.db"), test::test_options());
  const auto c = s.create_campaign(test::sample_campaign(), test::sample_runs(2));
  const RunId run = c.run_ids[0];
  const auto bytes = test::recording_bytes(100);

  EXPECT_NE(store_error([&] {
              s.store_recording(run, NewRecording{.bytes = bytes});
            }).find("pending → recorded is not allowed"),
            std::string::npos);
  EXPECT_NE(store_error([&] {
              s.store_analysis(run, test::sample_analysis("eskf", "paper", 3));
            }).find("has no stored recording"),
            std::string::npos);
  EXPECT_NE(store_error([&] {
              s.store_truth(run, NewTruth{.method = "sim", .program_version = "v"});
            }).find("has no stored recording"),
            std::string::npos);
  s.mark_run_started(run, {});
  EXPECT_NE(store_error([&] { s.mark_run_started(run, {}); }).find("running → running"),
            std::string::npos);
  EXPECT_NE(store_error([&] { s.mark_run_complete(run); }).find("running → complete"),
            std::string::npos);
  s.store_recording(run, NewRecording{.bytes = bytes});
  EXPECT_NE(store_error([&] {
              s.store_recording(run, NewRecording{.bytes = bytes});
            }).find("recorded → recorded"),
            std::string::npos);
  EXPECT_NE(store_error([&] { s.mark_run_complete(run); }).find("recorded → complete"),
            std::string::npos);
  NewAnalysis dup = test::sample_analysis("eskf", "paper", 3);
  dup.metrics.push_back(dup.metrics[0]);
  EXPECT_NE(store_error([&] { s.store_analysis(run, dup); }).find("given twice"),
            std::string::npos);
  EXPECT_NE(store_error([&] {
              s.store_calibration(run, {.kind = "flux", .program_version = "v"});
            }).find("unknown calibration kind 'flux'"),
            std::string::npos);
  NewAnalysis foreign_truth = test::sample_analysis("eskf", "paper", 3);
  foreign_truth.truth_id = 999;
  EXPECT_NE(store_error([&] { s.store_analysis(run, foreign_truth); }).find("not a truth of run"),
            std::string::npos);
  s.store_analysis(run, test::sample_analysis("eskf", "paper", 3));
  s.mark_run_complete(run);
  EXPECT_NE(store_error([&] { s.mark_run_failed(run, "late fault"); }).find("complete → failed"),
            std::string::npos);
  EXPECT_NE(store_error([&] { s.add_attempt(run); }).find("only a failed or interrupted"),
            std::string::npos);
  EXPECT_NE(store_error([&] { s.mark_run_failed(c.run_ids[1], ""); }).find("reason must not be"),
            std::string::npos);
  EXPECT_NE(store_error([&] { s.mark_run_started(12345, {}); }).find("no run with id 12345"),
            std::string::npos);
  // A re-analysis of a complete run is stored beside the old one; the status stays complete.
  s.store_analysis(run, test::sample_analysis("eskf", "paper", 3));
  EXPECT_EQ(s.run(run)->status, RunStatus::kComplete);
  EXPECT_EQ(s.load_analyses(run).size(), 2u);
  test::expect_consistent(dir.file("rig.db"));
}

TEST(Store, TheSchemaItselfRefusesInconsistentWrites) {
  // Whoever writes (a script, plain sqlite3), the triggers keep the invariants.
  TempDir dir;
  Store s(dir.file("rig.db"), test::test_options());
  const auto c = s.create_campaign(test::sample_campaign(), test::sample_runs(2));
  Database& db = s.database();
  auto sql_error = [&](const std::string& sql) {
    try {
      db.exec(sql);
    } catch (const DbError& e) {
      return std::string(e.what());
    }
    return std::string("(accepted)");
  };
  const std::string run = std::to_string(c.run_ids[0]);
  EXPECT_NE(sql_error("UPDATE runs SET status = 'interrupted' WHERE id = " + run)
                .find("run status transition not allowed"),
            std::string::npos);
  db.exec("UPDATE runs SET status = 'running' WHERE id = " + run);
  EXPECT_NE(sql_error("UPDATE runs SET status = 'recorded' WHERE id = " + run)
                .find("needs a stored recording"),
            std::string::npos);
  EXPECT_NE(sql_error("INSERT INTO analyses (run_id, estimator, init_mode, params_fingerprint, "
                      "program_version, metric_count, created_at) VALUES (" +
                      run + ", 'eskf', 'paper', '', 'v', 0, 'now')")
                .find("analysis needs the run's recording"),
            std::string::npos);
  EXPECT_NE(sql_error("INSERT INTO runs (uuid, run_number, campaign_id, campaign_run_number, "
                      "name, kind, status, created_at) VALUES "
                      "('00000000-0000-4000-8000-000000000000', 99, 1, 9, 'x', 'rotation', "
                      "'complete', 'now')")
                .find("must start pending"),
            std::string::npos);
  EXPECT_NE(sql_error("UPDATE runs SET plan = 'not json' WHERE id = " + run).find("CHECK"),
            std::string::npos);
  const auto bytes = test::recording_bytes(64);
  s.store_recording(c.run_ids[0], NewRecording{.bytes = bytes});
  EXPECT_NE(
      sql_error("UPDATE recordings SET bytes = x'00' WHERE run_id = " + run).find("immutable"),
      std::string::npos);
  EXPECT_NE(sql_error("DELETE FROM recordings WHERE run_id = " + run).find("cannot be deleted"),
            std::string::npos);
  EXPECT_NE(sql_error("UPDATE runs SET status = 'analysed' WHERE id = " + run)
                .find("needs a stored analysis"),
            std::string::npos);
  test::expect_consistent(dir.file("rig.db"));
}

TEST(Store, InvariantCheckFindsDamage) {
  TempDir dir;
  const auto path = dir.file("rig.db");
  {
    Store s(path, test::test_options());
    const auto c = s.create_campaign(test::sample_campaign(), test::sample_runs(1));
    const auto bytes = test::recording_bytes(4096);
    const RunId run = recorded_run(s, c, 0, bytes);
    const AnalysisId a = s.store_analysis(run, test::sample_analysis("pcf", "paper", 5));
    EXPECT_TRUE(s.check_invariants().empty());
    // Damage that only a hand edit with the triggers removed could do.
    s.database().exec("DROP TRIGGER recordings_immutable");
    s.database().exec("UPDATE recordings SET bytes = zeroblob(4096)");
    s.database().exec("DELETE FROM metrics WHERE analysis_id = " + std::to_string(a) +
                      " AND name = 'metric_100'");
    const auto problems = s.check_invariants();
    ASSERT_EQ(problems.size(), 2u);
    EXPECT_NE(problems[0].find("declares 5 metrics but has 4"), std::string::npos) << problems[0];
    EXPECT_NE(problems[1].find("CRC-32"), std::string::npos) << problems[1];
    EXPECT_NE(store_error([&] { s.load_recording(run); }).find("is corrupt"), std::string::npos);
  }
}

TEST(Store, RetriesAndResumeNeverCountAHalfFinishedRun) {
  TempDir dir;
  Store s(dir.file("rig.db"), test::test_options());
  const auto c = s.create_campaign(test::sample_campaign(), test::sample_runs(4));
  const auto bytes = test::recording_bytes(256);
  auto first = [&] { return s.first_incomplete_run(c.id); };

  ASSERT_EQ(first()->id, c.run_ids[0]);  // nothing started
  // Run 1 completes.
  recorded_run(s, c, 0, bytes);
  EXPECT_EQ(first()->id, c.run_ids[0]) << "recorded is not complete";
  s.store_analysis(c.run_ids[0], test::sample_analysis("eskf", "paper", 2));
  EXPECT_EQ(first()->id, c.run_ids[0]) << "analysed is not complete";
  s.mark_run_complete(c.run_ids[0]);
  EXPECT_EQ(first()->id, c.run_ids[1]);

  // Run 2 crashes while running: on resume it is found half-finished, interrupted, retried.
  s.mark_run_started(c.run_ids[1], test::sample_devices());
  auto half = first();
  EXPECT_EQ(half->id, c.run_ids[1]);
  EXPECT_EQ(half->status, RunStatus::kRunning);
  s.mark_run_interrupted(half->id, "found running on resume (crash)");
  const RunId retry = s.add_attempt(half->id);
  auto next = first();
  EXPECT_EQ(next->id, retry);
  EXPECT_EQ(next->attempt, 2);
  EXPECT_EQ(next->campaign_run_number, 2);
  EXPECT_EQ(next->status, RunStatus::kPending);
  EXPECT_EQ(next->seed, s.run(half->id)->seed);
  EXPECT_NE(store_error([&] { s.add_attempt(half->id); }).find("attempt 2 exists"),
            std::string::npos);
  // The retry fails too; the policy gives the slot up.
  s.mark_run_started(retry, test::sample_devices());
  s.mark_run_failed(retry, "turntable stall");
  s.mark_run_skipped(retry, "failed twice: max_attempts 2");
  EXPECT_EQ(first()->id, c.run_ids[2]);
  // Run 3 skipped before it started (stop-campaign policy would leave it pending instead).
  s.mark_run_skipped(c.run_ids[2], "device missing");
  EXPECT_EQ(first()->id, c.run_ids[3]);
  recorded_run(s, c, 3, bytes);
  s.store_analysis(c.run_ids[3], test::sample_analysis("eskf", "paper", 2));
  s.mark_run_complete(c.run_ids[3]);
  EXPECT_FALSE(first());

  const auto runs = s.runs_of_campaign(c.id);
  ASSERT_EQ(runs.size(), 5u);
  EXPECT_EQ(runs[1].attempt, 1);
  EXPECT_EQ(runs[2].attempt, 2);
  EXPECT_EQ(runs[2].exit_reason, "failed twice: max_attempts 2; was failed: turntable stall");
  EXPECT_EQ(runs[2].run_number, 5);  // global numbering counts attempts, in creation order

  Statement sum(s.database(),
                "SELECT runs, runs_complete, runs_skipped, attempts, attempts_failed, "
                "attempts_interrupted FROM v_campaign_summary WHERE campaign_id = ?");
  sum.bind_int(1, c.id);
  ASSERT_TRUE(sum.step());
  EXPECT_EQ(sum.column_int(0), 4);
  EXPECT_EQ(sum.column_int(1), 2);
  EXPECT_EQ(sum.column_int(2), 2);
  EXPECT_EQ(sum.column_int(3), 4);  // started: 1, 2a, 2b, 4 (3 was skipped before it started)
  EXPECT_EQ(sum.column_int(4), 0);  // the failed attempt is now 'skipped' (its reason kept)
  EXPECT_EQ(sum.column_int(5), 1);
  test::expect_consistent(dir.file("rig.db"));
}

TEST(Store, CampaignStatusFollowsItsTransitions) {
  TempDir dir;
  Store s(dir.file("rig.db"), test::test_options());
  const auto c = s.create_campaign(test::sample_campaign(), test::sample_runs(1));
  s.set_campaign_status(c.id, CampaignStatus::kPaused, "Ctrl+C");
  EXPECT_FALSE(s.campaign(c.id)->ended_at);
  s.set_campaign_status(c.id, CampaignStatus::kRunning, "resume");
  s.set_campaign_status(c.id, CampaignStatus::kAborted, "operator abort");
  EXPECT_TRUE(s.campaign(c.id)->ended_at);
  EXPECT_EQ(s.campaign(c.id)->status_reason, "operator abort");
  s.set_campaign_status(c.id, CampaignStatus::kRunning, "resume");
  s.set_campaign_status(c.id, CampaignStatus::kComplete, "");
  EXPECT_NE(store_error([&] {
              s.set_campaign_status(c.id, CampaignStatus::kRunning, "again");
            }).find("complete → running is not allowed"),
            std::string::npos);
  EXPECT_NE(store_error([&] { s.add_run(c.id, test::sample_runs(1)[0]); }).find("is complete"),
            std::string::npos);
}

TEST(Store, EventsAreRecordedWithTheirCampaign) {
  TempDir dir;
  Store s(dir.file("rig.db"), test::test_options());
  const auto a = s.create_campaign(test::sample_campaign("a"), test::sample_runs(1));
  const auto b = s.create_campaign(test::sample_campaign("b"), test::sample_runs(1));
  const EventId e = s.record_event(NewEvent{.campaign_id = a.id,
                                            .run_id = a.run_ids[0],
                                            .kind = "interrupt",
                                            .reason = "Ctrl+C once",
                                            .details = {{"signal", 2}},
                                            .rig_time_ns = 123'000'000'000});
  const auto events = s.events_of_campaign(a.id);
  EXPECT_EQ(events.back().id, e);
  EXPECT_EQ(events.back().kind, "interrupt");
  EXPECT_EQ(events.back().rig_time_ns, 123'000'000'000);
  EXPECT_EQ(events.back().details.at("signal"), 2);
  EXPECT_NE(
      store_error([&] {
        s.record_event(NewEvent{.campaign_id = b.id, .run_id = a.run_ids[0], .kind = "fault"});
      }).find("belongs to campaign"),
      std::string::npos);
  Statement v(s.database(), "SELECT campaign, kind, reason FROM v_events WHERE event_id = ?");
  v.bind_int(1, e);
  ASSERT_TRUE(v.step());
  EXPECT_EQ(v.column_text(0), "a");
  EXPECT_EQ(v.column_text(2), "Ctrl+C once");
}

TEST(Store, DeterministicIdsReproduceAcrossDatabasesAndStayUnique) {
  TempDir dir;
  auto ids = [&](const std::string& name, std::optional<std::uint64_t> seed) {
    Store s(dir.file(name), test::test_options());
    NewCampaign nc = test::sample_campaign();
    nc.id_seed = seed;
    std::vector<std::string> out;
    for (int k = 0; k < 2; ++k) {  // the same campaign twice in one database
      const auto c = s.create_campaign(nc, test::sample_runs(2));
      out.push_back(c.uuid);
      for (const RunId r : c.run_ids) out.push_back(s.run(r)->uuid);
    }
    s.mark_run_started(1, {});
    s.mark_run_failed(1, "x");
    out.push_back(s.run(s.add_attempt(1))->uuid);
    return out;
  };
  const auto a = ids("a.db", 42);
  const auto b = ids("b.db", 42);
  const auto other = ids("c.db", 43);
  const auto random = ids("d.db", std::nullopt);
  EXPECT_EQ(a, b);
  EXPECT_EQ(std::set<std::string>(a.begin(), a.end()).size(), a.size());
  for (std::size_t i = 0; i < a.size(); ++i) {
    EXPECT_NE(a[i], other[i]);
    EXPECT_EQ(a[i][14], '8');
    EXPECT_EQ(random[i][14], '4');
  }
}

TEST(Store, UuidPrefixLookupTakesThePrefixLiterally) {
  TempDir dir;
  Store s(dir.file("rig.db"), test::test_options());
  NewCampaign nc = test::sample_campaign();
  nc.id_seed = 1;
  const auto c = s.create_campaign(nc, {});
  EXPECT_EQ(s.campaign_by_uuid_prefix(c.uuid.substr(0, 6))->id, c.id);
  std::string upper = c.uuid.substr(0, 8);
  for (char& ch : upper) ch = static_cast<char>(std::toupper(static_cast<unsigned char>(ch)));
  EXPECT_EQ(s.campaign_by_uuid_prefix(upper)->id, c.id);
  EXPECT_FALSE(s.campaign_by_uuid_prefix("%%%%"));
  EXPECT_FALSE(s.campaign_by_uuid_prefix("'; DROP TABLE runs; --"));
  EXPECT_NE(store_error([&] { s.campaign_by_uuid_prefix("ab"); }).find("too short"),
            std::string::npos);
  EXPECT_EQ(count_rows(s.database(), "SELECT count(*) FROM runs"), 0);
}

TEST(Store, ViewsAnswerTheCommonQuestions) {
  TempDir dir;
  Store s(dir.file("rig.db"), test::test_options());
  const auto c = s.create_campaign(test::sample_campaign(), test::sample_runs(3));
  const auto bytes = test::recording_bytes(1000);
  for (std::size_t i = 0; i < 2; ++i) {
    const RunId r = recorded_run(s, c, i, bytes);
    for (const char* est : {"dcf", "eskf"}) {
      NewAnalysis a = test::sample_analysis(est, "paper", 0);
      a.metrics = {{"q_rmse_w", 0.01 * static_cast<double>(i + 1), "1"},
                   {"q_rmse_x", 0.02, "1"},
                   {"q_rmse_y", 0.03, "1"},
                   {"q_rmse_z", 0.04, "1"},
                   {"total_error_rmse_deg", 1.5, "deg"}};
      s.store_analysis(r, a);
    }
    s.mark_run_complete(r);
  }
  // A re-analysis of run 1 with eskf: only the newest shows in the views.
  NewAnalysis again = test::sample_analysis("eskf", "paper", 0);
  again.metrics = {{"q_rmse_w", 0.5, "1"}};
  s.store_analysis(c.run_ids[0], again);
  s.mark_run_started(c.run_ids[2], test::sample_devices());
  s.mark_run_failed(c.run_ids[2], "module link lost");

  Statement t5(s.database(),
               "SELECT campaign_run_number, estimator, q_rmse_w, q_rmse_z, gyro_bias_rmse_x "
               "FROM v_table5 WHERE campaign_id = ? ORDER BY campaign_run_number, estimator");
  t5.bind_int(1, c.id);
  std::vector<std::tuple<std::int64_t, std::string, double, double, bool>> rows;
  while (t5.step()) {
    rows.emplace_back(t5.column_int(0), t5.column_text(1), t5.column_double(2), t5.column_double(3),
                      t5.is_null(4));
  }
  ASSERT_EQ(rows.size(), 4u);
  EXPECT_EQ(rows[0], std::make_tuple(std::int64_t{1}, std::string("dcf"), 0.01, 0.04, true));
  EXPECT_EQ(std::get<2>(rows[1]), 0.5);  // the newest eskf analysis of run 1
  EXPECT_TRUE(std::isnan(std::get<3>(rows[1])));
  EXPECT_EQ(std::get<2>(rows[3]), 0.02);

  Statement failed(s.database(), "SELECT run_id, status, exit_reason FROM v_failed_runs");
  ASSERT_TRUE(failed.step());
  EXPECT_EQ(failed.column_int(0), c.run_ids[2]);
  EXPECT_EQ(failed.column_text(2), "module link lost");
  EXPECT_FALSE(failed.step());

  Statement summary(s.database(),
                    "SELECT status, recording_bytes, recording_crc32, analysis_count, "
                    "module_serial FROM v_run_summary ORDER BY run_id");
  ASSERT_TRUE(summary.step());
  EXPECT_EQ(summary.column_text(0), "complete");
  EXPECT_EQ(summary.column_int(1), 1000);
  EXPECT_EQ(summary.column_text(2), fmt::format("{:08x}", fw::crc32(bytes)));
  EXPECT_EQ(summary.column_int(3), 3);
  EXPECT_EQ(summary.column_text(4), "M-0042");

  EXPECT_EQ(count_rows(s.database(),
                       "SELECT count(*) FROM v_metrics_by_run_estimator WHERE rate_dps = 18 "
                       "AND estimator = 'eskf'"),
            1);
  test::expect_consistent(dir.file("rig.db"));
}

TEST(Store, NoiseModelsAnalyseStaticRuns) {
  TempDir dir;
  Store s(dir.file("rig.db"), test::test_options());
  NewRun allan;
  allan.name = "allan-7h";
  allan.kind = RunKind::kStatic;
  allan.record_s = 7 * 3600.0;
  const auto c = s.create_campaign(test::sample_campaign("allan"), std::vector<NewRun>{allan});
  recorded_run(s, c, 0, test::recording_bytes(2000));
  s.store_noise_model(c.run_ids[0],
                      NewNoiseModel{.sensor = "gyr",
                                    .method = "allan-overlapping",
                                    .model = {{"arw_deg_sqrt_s", {0.025, 0.046, 0.007}}},
                                    .program_version = "v"});
  EXPECT_EQ(s.run(c.run_ids[0])->status, RunStatus::kAnalysed);
  s.mark_run_complete(c.run_ids[0]);
  const auto models = s.load_noise_models(c.run_ids[0]);
  ASSERT_EQ(models.size(), 1u);
  EXPECT_EQ(models[0].model.at("arw_deg_sqrt_s")[1], 0.046);
  EXPECT_EQ(count_rows(s.database(), "SELECT count(*) FROM v_noise_models WHERE sensor = 'gyr'"),
            1);
  EXPECT_NE(store_error([&] {
              s.store_noise_model(c.run_ids[0], {.sensor = "baro", .program_version = "v"});
            }).find("gyr, acc or mag"),
            std::string::npos);
  test::expect_consistent(dir.file("rig.db"));
}

TEST(Store, SecondStoreOnTheSameFileSeesCommittedStages) {
  TempDir dir;
  const auto path = dir.file("rig.db");
  Store writer(path, test::test_options());
  const auto c = writer.create_campaign(test::sample_campaign(), test::sample_runs(1));
  Store reader(path, test::test_options());
  EXPECT_EQ(reader.migration().from_version, latest_schema_version());
  writer.mark_run_started(c.run_ids[0], {});
  EXPECT_EQ(reader.run(c.run_ids[0])->status, RunStatus::kRunning);
}

}  // namespace
}  // namespace imurig::db
