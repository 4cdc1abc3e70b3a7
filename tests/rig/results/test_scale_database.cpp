// The synthetic scale database (rig db generate) at a small size: consistent by the store's own
// invariants, the counts asked for, raw bytes only for the asked fraction, reproducible from its
// seed, and the common queries planned through indexes (no full scan of analyses or metrics).
#include <gtest/gtest.h>

#include "estimators/registry.hpp"

#include <cstdlib>
#include <filesystem>

#include <unistd.h>

#include "db/store.hpp"
#include "rig/module/recording_decoder.hpp"
#include "rig/results/compare.hpp"
#include "rig/results/run_queries.hpp"
#include "rig/results/scale_database.hpp"

namespace imurig::results {
namespace {

namespace fs = std::filesystem;

class ScaleDatabase : public ::testing::Test {
 protected:
  void SetUp() override {
    std::string pattern = (fs::temp_directory_path() / "imurig-scale-XXXXXX").string();
    ASSERT_NE(::mkdtemp(pattern.data()), nullptr);
    dir_ = pattern;
  }
  void TearDown() override {
    std::error_code ec;
    fs::remove_all(dir_, ec);
  }
  fs::path dir_;
};

std::string plan_of(db::Store& store, const std::string& sql, const std::vector<SqlValue>& params) {
  db::Statement st(store.database(), "EXPLAIN QUERY PLAN " + sql);
  bind_all(st, SqlWhere{.sql = "", .params = params});
  std::string plan;
  while (st.step()) plan += st.column_text(3) + "\n";
  return plan;
}

TEST_F(ScaleDatabase, ConsistentCountsAndReproducible) {
  const ScaleDatabaseOptions options{.runs = 120,
                                     .runs_per_campaign = 25,
                                     .raw_fraction = 0.05,
                                     .failure_fraction = 0.05,
                                     .seed = 7,
                                     .raw_record_s = 2.0};
  const ScaleDatabaseReport r = generate_scale_database(dir_ / "a.db", options);
  EXPECT_EQ(r.runs, 120);
  EXPECT_GE(r.campaigns, 5);
  // Every estimator in both init modes for each successful attempt.
  const auto per_run = static_cast<std::int64_t>(est::estimator_names().size() * 2);
  EXPECT_EQ(r.analyses, (r.runs - r.failed_runs) * per_run);
  EXPECT_GT(r.failed_runs, 0);
  EXPECT_EQ(r.raw_recordings, (r.runs - r.failed_runs) / 20);

  db::Store store(dir_ / "a.db");
  EXPECT_TRUE(store.check_invariants().empty());
  db::Statement count(store.database(), "SELECT count(*), sum(bytes IS NOT NULL) FROM recordings");
  ASSERT_TRUE(count.step());
  EXPECT_EQ(count.column_int(0), r.runs - r.failed_runs);
  EXPECT_EQ(count.column_int(1), r.raw_recordings);

  // The kept raw recordings are module recording files that decode.
  db::Statement raw(store.database(), "SELECT run_id FROM recordings WHERE bytes IS NOT NULL");
  ASSERT_TRUE(raw.step());
  const auto rec = store.load_recording(raw.column_int(0));
  ASSERT_TRUE(rec.has_value());
  const module::DecodedRecording decoded = module::decode_recording(rec->bytes);
  EXPECT_TRUE(decoded.has_header());
  EXPECT_EQ(decoded.imu.gyr.size(), 200u);

  // Same seed, same metrics (uuids and values).
  generate_scale_database(dir_ / "b.db", options);
  db::Store again(dir_ / "b.db");
  const io::ResultTable first = query_results(store, {});
  const io::ResultTable second = query_results(again, {});
  ASSERT_EQ(first.rows().size(), second.rows().size());
  EXPECT_EQ(first.rows(), second.rows());
  EXPECT_THROW(generate_scale_database(dir_ / "a.db", options), std::runtime_error);
}

TEST_F(ScaleDatabase, CommonQueriesUseIndexes) {
  generate_scale_database(
      dir_ / "q.db", {.runs = 60, .runs_per_campaign = 20, .failure_fraction = 0.0, .seed = 3});
  db::Store store(dir_ / "q.db");
  RunFilter f;
  parse_rate_filter("90", f);
  f.estimators = {"eskf"};
  const SqlWhere runs = run_where(f);
  const SqlWhere analyses = analysis_where(f);
  std::vector<SqlValue> params = runs.params;
  params.insert(params.end(), analyses.params.begin(), analyses.params.end());
  const std::string plan = plan_of(
      store,
      "SELECT a.id FROM runs AS r JOIN campaigns AS c ON c.id = r.campaign_id JOIN analyses AS a "
      "ON a.run_id = r.id WHERE " +
          runs.sql + " AND " + std::string(kNewestAnalysisSql) + " AND " + analyses.sql,
      params);
  EXPECT_NE(plan.find("runs_by_rate"), std::string::npos) << plan;
  EXPECT_EQ(plan.find("SCAN a"), std::string::npos) << plan;
  EXPECT_EQ(plan.find("SCAN metrics"), std::string::npos) << plan;

  // The same query gives exactly the rows a filter in C++ would.
  const io::ResultTable t = query_results(store, f);
  EXPECT_EQ(t.rows().size(), 12u * 2u);  // 60 runs / 5 rates × 2 init modes
  for (const auto& row : t.rows()) {
    EXPECT_EQ(std::get<double>(row[5]), 90.0);
    EXPECT_EQ(std::get<std::string>(row[9]), "eskf");
  }
  RunFilter campaign;
  campaign.campaign = "scale-002";
  const auto samples = fetch_metric(store, campaign, "total_error_rmse_deg");
  EXPECT_EQ(samples.size(), 20u * est::estimator_names().size() * 2u);
}

}  // namespace
}  // namespace imurig::results
