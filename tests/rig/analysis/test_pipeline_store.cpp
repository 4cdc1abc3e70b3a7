// The store-backed pipeline (rig/analysis/stored_run.hpp): a stored run re-analysed twice gives
// exactly the stored metrics, a changed parameter a new analysis beside the old ones, a static
// run its noise models, and the error cases name the run.
#include <gtest/gtest.h>

#include <unistd.h>

#include <filesystem>
#include <string>

#include "db/metric_rows.hpp"
#include "db/store.hpp"
#include "rig/analysis/run_estimators.hpp"
#include "rig/analysis/stored_run.hpp"
#include "tests/rig/analysis/stored_run_fixture.hpp"
#include "tests/support/error_text.hpp"

namespace imurig::analysis {
namespace {

using ::imurig::test::error_of;

namespace fs = std::filesystem;

class StoredRunTest : public ::testing::Test {
 protected:
  void SetUp() override {
    dir_ = fs::temp_directory_path() /
           ("imurig_stored_run_" + std::to_string(::getpid()) + "_" +
            ::testing::UnitTest::GetInstance()->current_test_info()->name());
    fs::remove_all(dir_);
    fs::create_directories(dir_);
    store_ = std::make_unique<db::Store>(dir_ / "rig.db");
  }
  void TearDown() override {
    EXPECT_EQ(store_->database().integrity_check(), std::vector<std::string>{"ok"});
    EXPECT_TRUE(store_->check_invariants().empty());
    store_.reset();
    fs::remove_all(dir_);
  }

  testing::StoredRun store_turning() {
    return testing::store_simulated(*store_, testing::turning_recording(), "rate-90",
                                    db::RunKind::kRotation, 90.0, 2.0, testing::kTurningRecordS);
  }

  fs::path dir_;
  std::unique_ptr<db::Store> store_;
};

StoredRunOptions options() {
  StoredRunOptions o;
  o.pipeline.threads = 2;
  return o;
}

TEST_F(StoredRunTest, ReanalysisReproducesTheStoredMetricsExactly) {
  const testing::StoredRun run = store_turning();
  const StoredAnalysis first = analyse_stored_run(*store_, run.run, options());
  ASSERT_EQ(first.analyses.size(), est::estimator_names().size() * 2);
  EXPECT_EQ(first.truth_id, run.truth);
  EXPECT_EQ(first.calibrations.size(), 2u);
  EXPECT_EQ(store_->run(run.run)->status, db::RunStatus::kAnalysed);

  // The stored rows are the pipeline's metrics, bit for bit.
  const std::vector<db::AnalysisRecord> stored = store_->load_analyses(run.run);
  ASSERT_EQ(stored.size(), first.analyses.size());
  for (std::size_t i = 0; i < stored.size(); ++i) {
    const EstimatorAnalysis& a = first.result.analyses[i];
    EXPECT_EQ(stored[i].id, first.analyses[i]);
    EXPECT_EQ(stored[i].estimator, a.estimator);
    EXPECT_EQ(stored[i].init_mode, to_string(a.init));
    EXPECT_EQ(stored[i].truth_id, run.truth);
    EXPECT_EQ(stored[i].params_fingerprint, a.params_fingerprint);
    EXPECT_EQ(stored[i].params, a.params);
    EXPECT_EQ(stored[i].options.at("b0_source"), "truth");
    EXPECT_EQ(stored[i].program_version, imurig::program_version());
    EXPECT_FALSE(stored[i].has_estimates);
    EXPECT_EQ(db::metric_rows(db::run_metrics_from_rows(stored[i].metrics)),
              db::metric_rows(a.metrics));
  }

  // Again with the same parameters: new rows, the same metrics, the calibrations reused.
  const StoredAnalysis second = analyse_stored_run(*store_, run.run, options());
  EXPECT_EQ(second.calibrations, first.calibrations);
  EXPECT_EQ(store_->load_calibrations(run.run).size(), 2u);
  const std::vector<db::AnalysisRecord> both = store_->load_analyses(run.run);
  ASSERT_EQ(both.size(), 2 * stored.size());
  for (std::size_t i = 0; i < stored.size(); ++i) {
    const db::AnalysisRecord& again = both[stored.size() + i];
    EXPECT_NE(again.id, stored[i].id);
    EXPECT_EQ(again.params_fingerprint, stored[i].params_fingerprint);
    EXPECT_EQ(again.metrics, stored[i].metrics);
    EXPECT_EQ(again.diagnostics, stored[i].diagnostics);
  }

  // A changed parameter: a third analysis with another fingerprint; the old ones untouched.
  StoredRunOptions changed = options();
  changed.pipeline.estimators = {"pcf"};
  changed.pipeline.init_modes = {est::InitMode::kAligned};
  changed.pipeline.overrides = {{"pcf.kp", "2"}};
  const StoredAnalysis third = analyse_stored_run(*store_, run.run, changed);
  ASSERT_EQ(third.analyses.size(), 1u);
  const std::vector<db::AnalysisRecord> all = store_->load_analyses(run.run);
  ASSERT_EQ(all.size(), both.size() + 1);
  for (std::size_t i = 0; i < both.size(); ++i) {
    EXPECT_EQ(all[i].metrics, both[i].metrics);
    EXPECT_EQ(all[i].params_fingerprint, both[i].params_fingerprint);
  }
  const db::AnalysisRecord& pcf = all.back();
  EXPECT_EQ(pcf.estimator, "pcf");
  EXPECT_EQ(pcf.params.at("kp"), 2.0);
  const auto old_pcf = std::find_if(both.begin(), both.end(), [](const db::AnalysisRecord& a) {
    return a.estimator == "pcf" && a.init_mode == "aligned";
  });
  ASSERT_NE(old_pcf, both.end());
  EXPECT_NE(pcf.params_fingerprint, old_pcf->params_fingerprint);
  EXPECT_NE(pcf.metrics, old_pcf->metrics);
}

TEST_F(StoredRunTest, EstimatesAreStoredOnRequest) {
  const testing::StoredRun run = store_turning();
  StoredRunOptions o = options();
  o.store_estimates = true;
  o.pipeline.estimators = {"eskf"};
  o.pipeline.init_modes = {est::InitMode::kPaper};
  const StoredAnalysis a = analyse_stored_run(*store_, run.run, o);
  ASSERT_EQ(a.analyses.size(), 1u);
  const auto estimates = store_->load_estimates(a.analyses.front());
  ASSERT_TRUE(estimates);
  EXPECT_EQ(estimates->size(), testing::turning_recording().truth.size());
  EXPECT_EQ(estimates->back().q_wb.coeffs(),
            a.result.analyses.front().estimates.back().q_wb.coeffs());
}

TEST_F(StoredRunTest, StaticRunGetsNoiseModelsAndNoAnalyses) {
  const testing::StoredRun run = testing::store_simulated(
      *store_, testing::static_recording(), "allan", db::RunKind::kStatic, 0.0, std::nullopt, 60.0);
  const StoredAnalysis a = analyse_stored_run(*store_, run.run, options());
  EXPECT_TRUE(a.is_static);
  EXPECT_TRUE(a.analyses.empty());
  ASSERT_EQ(a.noise_models.size(), 2u);
  const std::vector<db::NoiseModelRecord> models = store_->load_noise_models(run.run);
  ASSERT_EQ(models.size(), 2u);
  EXPECT_EQ(models[0].sensor, "gyr");
  EXPECT_EQ(models[1].sensor, "acc");
  EXPECT_EQ(models[0].method, "allan-overlapping");
  EXPECT_TRUE(models[0].model.at("gyro").contains("x"));
  EXPECT_TRUE(models[1].model.at("acc").contains("z"));
  EXPECT_TRUE(store_->load_analyses(run.run).empty());
  EXPECT_EQ(store_->run(run.run)->status, db::RunStatus::kAnalysed);
}

TEST_F(StoredRunTest, ErrorsNameTheRun) {
  EXPECT_NE(error_of([&] { analyse_stored_run(*store_, 42, options()); }).find("no run with id 42"),
            std::string::npos);

  // A run that never recorded.
  db::NewCampaign c;
  c.name = "pending";
  c.program_version = "imurig test";
  db::NewRun r;
  r.name = "rate-18";
  const db::CreatedCampaign created = store_->create_campaign(c, std::span(&r, 1));
  std::string e = error_of([&] { analyse_stored_run(*store_, created.run_ids[0], options()); });
  EXPECT_NE(e.find("has no recording"), std::string::npos) << e;
  EXPECT_NE(e.find("rate-18"), std::string::npos) << e;

  // A rotation run without truth.
  testing::SimulatedRecording no_truth = testing::turning_recording();
  no_truth.truth.clear();
  const testing::StoredRun bare = testing::store_simulated(
      *store_, no_truth, "rate-90-bare", db::RunKind::kRotation, 90.0, 2.0, 120.0);
  e = error_of([&] { analyse_stored_run(*store_, bare.run, options()); });
  EXPECT_NE(e.find("has no truth"), std::string::npos) << e;
  EXPECT_NE(e.find("rate-90-bare"), std::string::npos) << e;
  EXPECT_TRUE(store_->load_analyses(bare.run).empty());
  EXPECT_EQ(store_->run(bare.run)->status, db::RunStatus::kRecorded);
}

TEST_F(StoredRunTest, RunsAreFoundByNumberUuidPrefixOrLast) {
  const testing::StoredRun run = store_turning();
  const db::RunRecord record = *store_->run(run.run);
  EXPECT_EQ(resolve_run(*store_, std::to_string(record.run_number)).id, run.run);
  EXPECT_EQ(resolve_run(*store_, record.uuid.substr(0, 6)).id, run.run);
  EXPECT_EQ(resolve_run(*store_, "last").id, run.run);
  EXPECT_NE(error_of([&] { resolve_run(*store_, "99"); }).find("no run with that number"),
            std::string::npos);
  EXPECT_NE(error_of([&] { resolve_run(*store_, "abc"); }).find("at least 4"), std::string::npos);
  EXPECT_NE(error_of([&] { resolve_run(*store_, "zzzz"); }).find("not a run number"),
            std::string::npos);
  EXPECT_NE(error_of([&] { resolve_run(*store_, "ffffffff"); }).find("no run number or uuid"),
            std::string::npos);
}

}  // namespace
}  // namespace imurig::analysis
