// `rig query` against a database with known contents (results_test_db.hpp): exact run numbers for
// every filter, every output format, and filter values with quotes, ';' and '%' taken literally.
#include <gtest/gtest.h>

#include <optional>
#include <sstream>
#include <string>

#include <nlohmann/json.hpp>

#include "rig/results/run_queries.hpp"
#include "tests/rig/results/results_test_db.hpp"

namespace imurig::results {
namespace {

class RunQueries : public test::SharedResultsDbTest {
 protected:
  std::vector<std::int64_t> run_numbers(const io::ResultTable& t, std::size_t column = 0) {
    std::vector<std::int64_t> out;
    for (const auto& row : t.rows()) out.push_back(std::get<std::int64_t>(row[column]));
    return out;
  }
  std::vector<std::int64_t> runs(const RunFilter& f, const QueryLimits& l = {}) {
    return run_numbers(query_runs(*store_, f, l));
  }
};

using Numbers = std::vector<std::int64_t>;

TEST_F(RunQueries, EveryRunWithoutFilter) {
  EXPECT_EQ(runs({}), (Numbers{1, 2, 3, 4, 5, 6, 7}));
  EXPECT_EQ(runs({}, {.limit = 2, .newest_first = true}), (Numbers{7, 6}));
}

TEST_F(RunQueries, RateExactAndRange) {
  RunFilter f;
  parse_rate_filter("90", f);
  EXPECT_EQ(runs(f), (Numbers{2, 3, 4, 5}));
  RunFilter range;
  parse_rate_filter("90:", range);
  EXPECT_EQ(runs(range), (Numbers{2, 3, 4, 5, 6}));
  RunFilter upto;
  parse_rate_filter(":18", upto);
  EXPECT_EQ(runs(upto), (Numbers{1, 7}));
  RunFilter bad;
  EXPECT_THROW(parse_rate_filter("fast", bad), std::invalid_argument);
  EXPECT_THROW(parse_rate_filter("90:18", bad), std::invalid_argument);
}

TEST_F(RunQueries, CampaignBySpecialCharacterNameIdAndUuid) {
  RunFilter f;
  f.campaign = "it's; 100%";
  EXPECT_EQ(runs(f), (Numbers{5, 6}));
  f.campaign = "%";
  EXPECT_TRUE(runs(f).empty());
  f.campaign = "it's; 100";  // no prefix or pattern matching on names
  EXPECT_TRUE(runs(f).empty());
  f.campaign = "#1";
  EXPECT_EQ(runs(f), (Numbers{1, 2, 3, 4}));
  const std::string uuid = store_->campaign(3)->uuid;
  f.campaign = uuid.substr(0, 6);
  EXPECT_EQ(runs(f), (Numbers{7}));
  f.campaign = "'; DROP TABLE runs; --";
  EXPECT_TRUE(runs(f).empty());
  EXPECT_EQ(runs({}).size(), 7u);  // still there
}

TEST_F(RunQueries, ModuleValuesAreLiteral) {
  RunFilter f;
  f.module_serial = "M_1";
  EXPECT_EQ(runs(f), (Numbers{5, 6}));
  f.module_serial = "M%";
  EXPECT_TRUE(runs(f).empty());
  f.module_serial = "M_";
  EXPECT_TRUE(runs(f).empty());
  RunFilter fw;
  fw.module_firmware = "1.1.0";
  EXPECT_EQ(runs(fw), (Numbers{5, 6, 7}));
}

TEST_F(RunQueries, SequenceByFileNameOrPath) {
  RunFilter f;
  f.sequence = "table4.toml";
  EXPECT_EQ(runs(f), (Numbers{1, 2, 3, 4}));
  f.sequence = "/lab/seq/fast.toml";
  EXPECT_EQ(runs(f), (Numbers{5, 6}));
  f.sequence = "able4.toml";  // not a file name
  EXPECT_TRUE(runs(f).empty());
}

TEST_F(RunQueries, StatusKindAndLatestAttempt) {
  RunFilter f;
  f.statuses = {"failed"};
  const io::ResultTable t = query_runs(*store_, f);
  ASSERT_EQ(run_numbers(t), (Numbers{3}));
  EXPECT_EQ(std::get<std::string>(t.rows()[0][9]), "stage stalled (FF ST)");
  f.statuses = {"complete", "recorded"};
  EXPECT_EQ(runs(f), (Numbers{1, 2, 4, 5, 6, 7}));
  RunFilter k;
  k.kind = "static";
  EXPECT_EQ(runs(k), (Numbers{7}));
  RunFilter latest;
  latest.latest_attempt_only = true;
  EXPECT_EQ(runs(latest), (Numbers{1, 2, 4, 5, 6, 7}));
  RunFilter bad;
  bad.statuses = {"done"};
  EXPECT_THROW(runs(bad), std::invalid_argument);
}

TEST_F(RunQueries, TimeRange) {
  RunFilter f;
  f.since = "2026-04-01";
  EXPECT_EQ(runs(f), (Numbers{5, 6, 7}));
  f.until = "2026-05-01T00:00Z";
  EXPECT_EQ(runs(f), (Numbers{5, 6}));
  RunFilter bad;
  bad.since = "April";
  EXPECT_THROW(runs(bad), std::invalid_argument);
  bad.since = "2026-13-01";
  EXPECT_THROW(runs(bad), std::invalid_argument);
}

TEST_F(RunQueries, DatesAreCalendarDatesAndTheErrorNamesTheOption) {
  auto error_of = [&](std::optional<std::string> since, std::optional<std::string> until) {
    RunFilter f;
    f.since = std::move(since);
    f.until = std::move(until);
    try {
      runs(f);
    } catch (const std::invalid_argument& e) {
      return std::string(e.what());
    }
    return std::string("(accepted)");
  };
  EXPECT_EQ(error_of("2026-02-31", std::nullopt),
            "--since '2026-02-31': 2026-02 has no day 31 (it has 28 days)");
  EXPECT_EQ(error_of(std::nullopt, "2026-04-31T10:00Z"),
            "--until '2026-04-31T10:00Z': 2026-04 has no day 31 (it has 30 days)");
  EXPECT_EQ(error_of("2025-02-29", std::nullopt),
            "--since '2025-02-29': 2025-02 has no day 29 (it has 28 days)");
  EXPECT_EQ(error_of("2026-03-00", std::nullopt),
            "--since '2026-03-00': 2026-03 has no day 00 (it has 31 days)");
  EXPECT_EQ(error_of("2026-03-01T24:00", std::nullopt),
            "--since '2026-03-01T24:00': time of day 24:00:00 is not 00:00:00 to 23:59:59");
  EXPECT_EQ(error_of("2026-03-01T12:60:00", std::nullopt),
            "--since '2026-03-01T12:60:00': time of day 12:60:00 is not 00:00:00 to 23:59:59");
  EXPECT_NE(error_of("2026-13-01", std::nullopt).find("month 13 is not 01 to 12"),
            std::string::npos);
  // Leap days and the last second of a day are dates and times.
  EXPECT_EQ(error_of("2028-02-29", "2026-12-31T23:59:59Z"), "(accepted)");
}

TEST_F(RunQueries, EstimatorAndMetricThreshold) {
  RunFilter f;
  f.estimators = {"dcf"};
  f.metrics = {parse_metric_condition("total_error_rmse_deg<4.03")};
  // dcf: 2 × (1 + rate/90) + 0.01 n → run 1: 2.23, run 2: 4.02, run 4: 4.04, run 5: 4.05.
  EXPECT_EQ(runs(f), (Numbers{1, 2}));
  f.metrics = {parse_metric_condition("total_error_rmse_deg >= 4.04")};
  EXPECT_EQ(runs(f), (Numbers{4, 5, 6}));
  EXPECT_THROW(parse_metric_condition("total_error_rmse_deg"), std::invalid_argument);
  EXPECT_THROW(parse_metric_condition("total<abc"), std::invalid_argument);
  RunFilter unknown;
  unknown.estimators = {"kalman"};
  EXPECT_THROW(runs(unknown), std::invalid_argument);
}

TEST_F(RunQueries, ResultsRowsAndValues) {
  RunFilter f;
  parse_rate_filter("90", f);
  f.estimators = {"eskf"};
  const io::ResultTable t = query_results(*store_, f, {"gyro_bias_rmse_z"});
  ASSERT_EQ(run_numbers(t), (Numbers{2, 4, 5}));
  const auto column = [&](const std::string& name) { return SharedResultsDbTest::column(t, name); };
  EXPECT_DOUBLE_EQ(std::get<double>(t.rows()[1][column("total_deg")]),
                   test::expected_total("eskf", 90, 4));
  EXPECT_DOUBLE_EQ(std::get<double>(t.rows()[2][column("q_rmse_z")]),
                   4 * test::expected_total("eskf", 90, 5) / 100.0);
  EXPECT_DOUBLE_EQ(std::get<double>(t.rows()[0][column("gyro_bias_rmse_z")]), 3 * 1e-3 * 0.5);
  EXPECT_EQ(std::get<std::string>(t.rows()[0][column("estimator")]), "eskf");
  EXPECT_THROW(query_results(*store_, f, {"no_such_metric"}), std::invalid_argument);

  RunFilter r6;
  r6.campaign = "it's; 100%";
  r6.estimators = {"dcf"};
  parse_rate_filter("270", r6);
  const io::ResultTable unsettled = query_results(*store_, r6);
  ASSERT_EQ(unsettled.rows().size(), 1u);
  EXPECT_TRUE(std::holds_alternative<std::monostate>(unsettled.rows()[0][column("settling_s")]));
}

TEST_F(RunQueries, OutputFormats) {
  RunFilter f;
  parse_rate_filter("90", f);
  const io::ResultTable t = query_runs(*store_, f);

  std::ostringstream csv;
  t.write(csv, io::OutputFormat::kCsv);
  std::istringstream lines(csv.str());
  std::string header, line;
  std::getline(lines, header);
  EXPECT_EQ(header.rfind("run,uuid,campaign,slot,attempt,name,kind,rate_dps,status", 0), 0u);
  Numbers csv_runs;
  while (std::getline(lines, line)) csv_runs.push_back(std::stoll(line.substr(0, line.find(','))));
  EXPECT_EQ(csv_runs, (Numbers{2, 3, 4, 5}));
  // RFC 4180 quotes only fields with ',', '"' or line breaks: ';' and '%' stay as they are.
  EXPECT_NE(csv.str().find(",it's; 100%,"), std::string::npos) << csv.str();

  std::ostringstream json;
  t.write(json, io::OutputFormat::kJson);
  const nlohmann::json parsed = nlohmann::json::parse(json.str());
  ASSERT_TRUE(parsed.is_array());
  Numbers json_runs;
  for (const auto& row : parsed) json_runs.push_back(row.at("run").get<std::int64_t>());
  EXPECT_EQ(json_runs, (Numbers{2, 3, 4, 5}));
  EXPECT_EQ(parsed[3].at("campaign"), "it's; 100%");
  EXPECT_EQ(parsed[1].at("reason"), "stage stalled (FF ST)");

  std::ostringstream jsonl;
  t.write(jsonl, io::OutputFormat::kJsonLines);
  std::istringstream jl(jsonl.str());
  Numbers jsonl_runs;
  while (std::getline(jl, line)) {
    jsonl_runs.push_back(nlohmann::json::parse(line).at("run").get<std::int64_t>());
  }
  EXPECT_EQ(jsonl_runs, (Numbers{2, 3, 4, 5}));

  std::ostringstream table;
  t.write(table, io::OutputFormat::kTable);
  const std::string text = table.str();
  EXPECT_EQ(std::count(text.begin(), text.end(), '\n'), 2 + 4);
}

TEST_F(RunQueries, CampaignsWithMatchingRuns) {
  RunFilter f;
  parse_rate_filter("270", f);
  const io::ResultTable t = query_campaigns(*store_, f);
  ASSERT_EQ(t.rows().size(), 1u);
  EXPECT_EQ(std::get<std::string>(t.rows()[0][2]), "it's; 100%");
  EXPECT_EQ(query_campaigns(*store_, {}).rows().size(), 3u);
}

TEST_F(RunQueries, OneRunInFull) {
  const RunDetail d = query_run(*store_, "4");
  EXPECT_NE(d.title.find("run 4"), std::string::npos);
  EXPECT_EQ(d.analyses.rows().size(), 3u);
  bool attempt_two = false;
  for (const auto& row : d.fields.rows()) {
    if (std::get<std::string>(row[0]) == "attempt") {
      attempt_two = std::get<std::int64_t>(row[1]) == 2;
    }
  }
  EXPECT_TRUE(attempt_two);
  EXPECT_FALSE(d.events.rows().empty());
  EXPECT_EQ(query_run(*store_, "last").title.find("run 7"), 0u);
  EXPECT_ANY_THROW(query_run(*store_, "99"));
}

}  // namespace
}  // namespace imurig::results
