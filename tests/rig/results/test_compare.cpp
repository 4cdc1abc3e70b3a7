// `rig compare` tables on the known database (results_test_db.hpp): means and spreads over
// repeated runs, the paper's Table 5 layout, grouping across campaigns and firmware.
#include <gtest/gtest.h>

#include <cmath>

#include "rig/results/compare.hpp"
#include "tests/rig/results/results_test_db.hpp"

namespace imurig::results {
namespace {

class Compare : public test::SharedResultsDbTest {};

TEST(CompareSummary, MeanSampleSdAndMissing) {
  const Summary s = summarise({1.0, 2.0, 4.0, std::nan("")});
  EXPECT_EQ(s.n, 3u);
  EXPECT_EQ(s.missing, 1u);
  EXPECT_DOUBLE_EQ(s.mean, 7.0 / 3.0);
  EXPECT_NEAR(s.sd,
              std::sqrt(((1 - 7.0 / 3) * (1 - 7.0 / 3) + (2 - 7.0 / 3) * (2 - 7.0 / 3) +
                         (4 - 7.0 / 3) * (4 - 7.0 / 3)) /
                        2.0),
              1e-15);
  EXPECT_EQ(s.min, 1.0);
  EXPECT_EQ(s.max, 4.0);
  EXPECT_TRUE(std::isnan(summarise({5.0}).sd));
}

TEST_F(Compare, EstimatorsByRateAveragesRepeatedRuns) {
  RunFilter f;
  f.campaign = "march";
  const io::ResultTable t = estimators_by_rate(fetch_metric(*store_, f, "total_error_rmse_deg"));
  // Rows: eskf, pcf, dcf (the paper's order), paper init only.
  ASSERT_EQ(t.rows().size(), 3u);
  EXPECT_EQ(std::get<std::string>(t.rows()[0][0]), "eskf");
  EXPECT_EQ(std::get<std::string>(t.rows()[2][0]), "dcf");
  // 90 °/s ran twice in "march" (runs 2 and 4); 18 °/s once (no sd column for it).
  EXPECT_EQ(t.columns().size(), 2u + 1u + 3u);
  const double a = test::expected_total("pcf", 90, 2), b = test::expected_total("pcf", 90, 4);
  EXPECT_DOUBLE_EQ(std::get<double>(t.rows()[1][column(t, "90 dps")]), (a + b) / 2);
  EXPECT_NEAR(std::get<double>(t.rows()[1][column(t, "90 dps sd")]),
              std::abs(a - b) / std::sqrt(2.0), 1e-12);
  EXPECT_EQ(std::get<std::int64_t>(t.rows()[1][column(t, "90 dps n")]), 2);
  EXPECT_DOUBLE_EQ(std::get<double>(t.rows()[0][column(t, "18 dps")]),
                   test::expected_total("eskf", 18, 1));
}

TEST_F(Compare, PaperTable5Layout) {
  RunFilter f;
  f.campaign = "march";
  const io::ResultTable t = paper_table5(*store_, f, "paper");
  // Columns: label, then slot × estimator: 1 ESKF, 1 PCF, 1 DCF, 2 ..., 3 ... (slot 3 = run 4,
  // the retry of the failed attempt).
  ASSERT_EQ(t.columns().size(), 1u + 9u);
  EXPECT_EQ(t.columns()[1].name, "1 ESKF");
  EXPECT_EQ(t.columns()[3].name, "1 DCF");
  EXPECT_EQ(t.columns()[7].name, "3 ESKF");
  ASSERT_EQ(t.rows().size(), 8u);  // rate + 4 quaternion + 3 bias rows
  EXPECT_EQ(std::get<std::string>(t.rows()[1][0]), "RMSE(q_w)");
  EXPECT_DOUBLE_EQ(std::get<double>(t.rows()[0][7]), 90.0);
  EXPECT_DOUBLE_EQ(std::get<double>(t.rows()[4][7]), 4 * test::expected_total("eskf", 90, 4) / 100);
  EXPECT_DOUBLE_EQ(std::get<double>(t.rows()[7][2]), 3e-3 * 1.0);  // pcf, bias z
  // Aligned init was never analysed: no columns.
  EXPECT_EQ(paper_table5(*store_, f, "aligned").columns().size(), 1u);
}

TEST_F(Compare, MetricAcrossFirmwareAndCampaigns) {
  RunFilter f;
  parse_rate_filter("90", f);
  f.estimators = {"eskf"};
  const std::vector<MetricSample> samples = fetch_metric(*store_, f, "total_error_rmse_deg");
  ASSERT_EQ(samples.size(), 3u);  // runs 2, 4, 5 (run 3 failed: no analysis)
  const io::ResultTable by_fw = metric_across(samples, GroupBy::kModuleFirmware);
  ASSERT_EQ(by_fw.rows().size(), 2u);
  EXPECT_EQ(std::get<std::string>(by_fw.rows()[0][0]), "1.0.0");
  EXPECT_EQ(std::get<std::int64_t>(by_fw.rows()[0][column(by_fw, "n")]), 2);
  EXPECT_DOUBLE_EQ(std::get<double>(by_fw.rows()[1][column(by_fw, "mean")]),
                   test::expected_total("eskf", 90, 5));
  EXPECT_TRUE(std::holds_alternative<std::monostate>(by_fw.rows()[1][column(by_fw, "sd")]));
  const io::ResultTable by_campaign = metric_across(samples, GroupBy::kCampaign);
  EXPECT_EQ(std::get<std::string>(by_campaign.rows()[1][0]), "it's; 100% (#2)");
  EXPECT_THROW(parse_group_by("colour"), std::invalid_argument);
  EXPECT_THROW(fetch_metric(*store_, f, "total_error"), std::invalid_argument);
}

}  // namespace
}  // namespace imurig::results
