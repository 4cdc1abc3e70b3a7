// Limits files and PASS / MARGINAL / FAIL on the known database (results_test_db.hpp).
#include <gtest/gtest.h>

#include <cmath>

#include "rig/results/limits.hpp"
#include "sequences/source_pos.hpp"
#include "tests/rig/results/results_test_db.hpp"

namespace imurig::results {
namespace {

std::string error_of(std::string_view text) {
  try {
    parse_limits(text, "limits.toml");
  } catch (const std::exception& e) {
    return e.what();
  }
  return "";
}

TEST(Limits, VerdictBands) {
  Limit l;
  l.high = 5.0;
  l.marginal_high = 3.0;
  EXPECT_EQ(l.judge(2.0), Verdict::kPass);
  EXPECT_EQ(l.judge(3.0), Verdict::kPass);  // bounds inclusive
  EXPECT_EQ(l.judge(4.0), Verdict::kMarginal);
  EXPECT_EQ(l.judge(5.0), Verdict::kMarginal);
  EXPECT_EQ(l.judge(5.5), Verdict::kFail);
  EXPECT_EQ(l.judge(std::nan("")), Verdict::kFail);
  l.low = 1.0;
  EXPECT_EQ(l.judge(0.5), Verdict::kFail);
}

TEST(Limits, ParsesEveryField) {
  const auto limits = parse_limits(R"(
[[limit]]
metric = "total_error_rmse_deg"
estimators = ["eskf", "pcf"]
init = "paper"
rate_dps = [0, 90]
high = 5
marginal_high = 3.5

[[limit]]
metric = "q_rmse_w"
low = 0.0
high = 0.1
)",
                                   "limits.toml");
  ASSERT_EQ(limits.size(), 2u);
  EXPECT_EQ(limits[0].estimators, (std::vector<std::string>{"eskf", "pcf"}));
  EXPECT_EQ(*limits[0].init_mode, "paper");
  EXPECT_EQ(*limits[0].rate_max_dps, 90.0);
  EXPECT_EQ(*limits[0].marginal_high, 3.5);
  EXPECT_EQ(limits[0].line, 2);
  EXPECT_EQ(*limits[1].low, 0.0);
}

TEST(Limits, ErrorsNameFileLineAndProblem) {
  EXPECT_NE(error_of("[[limit]]\nmetric = \"x\"\nhihg = 3\n").find("limits.toml:3"),
            std::string::npos);
  EXPECT_NE(error_of("[[limit]]\nmetric = \"x\"\nhihg = 3\n").find("unknown key 'hihg'"),
            std::string::npos);
  EXPECT_NE(error_of("[[limit]]\nmetric = \"x\"\n").find("needs 'low' or 'high'"),
            std::string::npos);
  EXPECT_NE(error_of("[[limit]]\nmetric = \"x\"\nhigh = 3\nmarginal_high = 4\n")
                .find("marginal_high = 4 is above high = 3"),
            std::string::npos);
  EXPECT_NE(error_of("[[limit]]\nmetric = \"x\"\nhigh = 3\nestimators = [\"kalman\"]\n")
                .find("unknown estimator 'kalman'"),
            std::string::npos);
  EXPECT_NE(error_of("[[limit]]\nhigh = 3\n").find("has no 'metric'"), std::string::npos);
  EXPECT_NE(error_of("").find("no [[limit]] tables"), std::string::npos);
  EXPECT_NE(error_of("[[limit]\n").find("limits.toml:1"), std::string::npos);
}

TEST(Limits, ChecksOnTheDatabase) {
  const test::ResultsTestDb db;
  db::Store store(db.path());
  // eskf at 90 °/s: 1.02 (run 2), 1.04 (run 4), 1.05 (run 5). pcf: 2.02, 2.04, 2.05.
  const auto limits = parse_limits(R"(
[[limit]]
metric = "total_error_rmse_deg"
estimators = ["eskf", "pcf"]
rate_dps = [90, 90]
marginal_high = 1.045
high = 2.03
)",
                                   "limits.toml");
  RunFilter f;
  const LimitReport r = check_limits(store, f, limits);
  ASSERT_EQ(r.checks.size(), 6u);
  EXPECT_EQ(r.pass, 2u);      // eskf runs 2 and 4
  EXPECT_EQ(r.marginal, 2u);  // eskf run 5, pcf run 2
  EXPECT_EQ(r.fail, 2u);      // pcf runs 4 and 5
  EXPECT_EQ(r.overall(), Verdict::kFail);
  const io::ResultTable runs = r.runs_table();
  ASSERT_EQ(runs.rows().size(), 3u);
  EXPECT_EQ(std::get<std::int64_t>(runs.rows()[0][0]), 2);
  EXPECT_EQ(std::get<std::string>(runs.rows()[0][8]), "MARGINAL");
  EXPECT_EQ(std::get<std::string>(runs.rows()[1][8]), "FAIL");
  EXPECT_EQ(std::get<std::string>(runs.rows()[2][8]), "FAIL");
  EXPECT_EQ(r.checks_table().rows().size(), 6u);

  // A metric some analyses lack (run 6's dcf has no settling time) fails those checks.
  const auto settling = parse_limits("[[limit]]\nmetric = \"settling_time_s\"\nhigh = 10\n", "l");
  RunFilter fast;
  parse_rate_filter("270", fast);
  fast.estimators = {"dcf"};
  const LimitReport s = check_limits(store, fast, settling);
  ASSERT_EQ(s.checks.size(), 1u);
  EXPECT_EQ(s.checks[0].verdict, Verdict::kFail);

  const auto unknown = parse_limits("\n[[limit]]\nmetric = \"total_err\"\nhigh = 10\n", "l.toml");
  try {
    check_limits(store, f, unknown, "l.toml");
    ADD_FAILURE() << "an unknown metric was accepted";
  } catch (const std::invalid_argument& e) {
    EXPECT_NE(std::string(e.what()).find("l.toml:2"), std::string::npos) << e.what();
  }
}

}  // namespace
}  // namespace imurig::results
