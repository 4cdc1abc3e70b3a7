// `rig analyze` end to end through the built binary on a database holding a run recorded by the
// simulated module: twice with the same parameters gives exactly the same metric rows, a changed
// --param a new analysis with another fingerprint, and the error cases are clear.
#include <gtest/gtest.h>

#include <sys/wait.h>
#include <unistd.h>

#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <sstream>
#include <string>

#include "db/store.hpp"
#include "estimators/registry.hpp"
#include "tests/rig/analysis/stored_run_fixture.hpp"
#include "tests/support/rig_cli.hpp"

namespace imurig {
namespace {

using ::imurig::test::RigResult;
using ::imurig::test::run_rig;
using ::imurig::test::slurp;

namespace fs = std::filesystem;

class CliAnalyze : public ::testing::Test {
 protected:
  void SetUp() override {
    dir_ = fs::temp_directory_path() / ("imurig_cli_analyze_" + std::to_string(::getpid()));
    fs::remove_all(dir_);
    fs::create_directories(dir_);
    db_ = dir_ / "rig.db";
    db::Store store(db_);
    run_ = analysis::testing::store_simulated(store, analysis::testing::turning_recording(),
                                              "rate-90", db::RunKind::kRotation, 90.0, 2.0,
                                              analysis::testing::kTurningRecordS)
               .run;
    run_number_ = store.run(run_)->run_number;
    uuid_ = store.run(run_)->uuid;
  }
  void TearDown() override { fs::remove_all(dir_); }

  std::string db_arg() const { return " --db " + db_.string(); }

  fs::path dir_;
  fs::path db_;
  db::RunId run_ = 0;
  std::int64_t run_number_ = 0;
  std::string uuid_;
};

TEST_F(CliAnalyze, TwiceReproducesTheMetricsAndAChangedParamAddsAnAnalysis) {
  const RigResult first =
      run_rig("analyze " + std::to_string(run_number_) + db_arg() + " --format csv --threads 2");
  ASSERT_EQ(first.exit_code, 0) << first.output;
  EXPECT_NE(first.output.find("run,analysis,estimator,init,q_rmse_w"), std::string::npos)
      << first.output;
  EXPECT_NE(first.output.find("eskf-lever,aligned"), std::string::npos);
  EXPECT_NE(first.output.find("b0 from truth"), std::string::npos) << first.output;

  const RigResult second = run_rig("analyze " + uuid_.substr(0, 8) + db_arg() + " --threads 1");
  ASSERT_EQ(second.exit_code, 0) << second.output;
  EXPECT_NE(second.output.find("total_rmse_deg"), std::string::npos) << second.output;

  std::vector<db::AnalysisRecord> two;
  {
    db::Store store(db_);
    two = store.load_analyses(run_);
  }
  const std::size_t n = est::estimator_names().size() * 2;
  ASSERT_EQ(two.size(), 2 * n);
  for (std::size_t i = 0; i < n; ++i) {
    EXPECT_EQ(two[i].estimator, two[n + i].estimator);
    EXPECT_EQ(two[i].params_fingerprint, two[n + i].params_fingerprint);
    EXPECT_EQ(two[i].metrics, two[n + i].metrics) << two[i].estimator << "/" << two[i].init_mode;
  }

  const RigResult third = run_rig("analyze last" + db_arg() +
                                  " --estimator eskf --init aligned --param eskf.acc_sigma=0.5"
                                  " --format json");
  ASSERT_EQ(third.exit_code, 0) << third.output;
  EXPECT_NE(third.output.find("\"estimator\": \"eskf\""), std::string::npos) << third.output;
  db::Store store(db_);
  const std::vector<db::AnalysisRecord> all = store.load_analyses(run_);
  ASSERT_EQ(all.size(), 2 * n + 1);
  for (std::size_t i = 0; i < 2 * n; ++i) EXPECT_EQ(all[i].metrics, two[i].metrics);
  EXPECT_EQ(all.back().estimator, "eskf");
  EXPECT_EQ(all.back().init_mode, "aligned");
  EXPECT_EQ(all.back().params.at("acc_sigma"), 0.5);
  for (std::size_t i = 0; i < n; ++i) {
    if (two[i].estimator == "eskf" && two[i].init_mode == "aligned") {
      EXPECT_NE(all.back().params_fingerprint, two[i].params_fingerprint);
    }
  }
  EXPECT_EQ(store.database().integrity_check(), std::vector<std::string>{"ok"});
  EXPECT_TRUE(store.check_invariants().empty());
}

TEST_F(CliAnalyze, ErrorsAreClear) {
  RigResult r = run_rig("analyze 99" + db_arg());
  EXPECT_NE(r.exit_code, 0);
  EXPECT_NE(r.output.find("run 99: no run with that number"), std::string::npos) << r.output;

  r = run_rig("analyze last" + db_arg() + " --estimator kalman");
  EXPECT_NE(r.exit_code, 0);
  EXPECT_NE(r.output.find("unknown estimator 'kalman'"), std::string::npos) << r.output;

  r = run_rig("analyze last" + db_arg() + " --param eskf.nope=1");
  EXPECT_NE(r.exit_code, 0);
  EXPECT_NE(r.output.find("nope"), std::string::npos) << r.output;

  r = run_rig("analyze last --db " + (dir_ / "missing.db").string());
  EXPECT_NE(r.exit_code, 0);
  EXPECT_NE(r.output.find("no such database"), std::string::npos) << r.output;
  EXPECT_FALSE(fs::exists(dir_ / "missing.db"));

  {
    db::Store store(db_);
    db::NewCampaign c;
    c.name = "pending";
    c.program_version = "imurig test";
    db::NewRun pending;
    pending.name = "rate-18";
    store.create_campaign(c, std::span(&pending, 1));
  }
  r = run_rig("analyze last" + db_arg());
  EXPECT_NE(r.exit_code, 0);
  EXPECT_NE(r.output.find("has no recording"), std::string::npos) << r.output;

  db::Store store(db_);
  EXPECT_TRUE(store.load_analyses(run_).empty());  // nothing stored by a failed command
}

}  // namespace
}  // namespace imurig
