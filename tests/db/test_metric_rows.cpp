// RunMetrics ↔ metrics rows: every field survives the trip through the database exactly.
#include <gtest/gtest.h>

#include <bit>
#include <cmath>
#include <set>

#include "db/metric_rows.hpp"
#include "estimators/quaternion.hpp"
#include "tests/db/db_test_support.hpp"

namespace imurig::db {
namespace {

// Real metrics from the estimators' own function on a small synthetic run.
est::RunMetrics computed_metrics() {
  const auto truth_samples = test::truth_series(12'000, 90.0, true);
  std::vector<est::EstimateSample> estimates(truth_samples.size());
  for (std::size_t i = 0; i < truth_samples.size(); ++i) {
    estimates[i].t_ns = truth_samples[i].t_ns;
    const double err = 0.02 * std::sin(0.001 * static_cast<double>(i));
    estimates[i].q_wb = truth_samples[i].q_wb * Quat(std::cos(err), std::sin(err), 0.0, 0.0);
    estimates[i].gyro_bias = *truth_samples[i].gyro_bias_rad_s + Vec3(1e-4, 0, 0);
  }
  return est::compute_run_metrics(truth_samples, estimates);
}

std::uint64_t bits(double v) {
  return std::bit_cast<std::uint64_t>(v);
}

void expect_same(const est::RunMetrics& a, const est::RunMetrics& b) {
  EXPECT_EQ(a.samples, b.samples);
  EXPECT_EQ(a.motion_samples, b.motion_samples);
  EXPECT_EQ(a.late_samples, b.late_samples);
  for (int i = 0; i < 4; ++i) {
    EXPECT_EQ(bits(a.quat_component_rmse_wxyz(i)), bits(b.quat_component_rmse_wxyz(i)));
  }
  ASSERT_EQ(a.gyro_bias_rmse_rad_s.has_value(), b.gyro_bias_rmse_rad_s.has_value());
  if (a.gyro_bias_rmse_rad_s) {
    for (int i = 0; i < 3; ++i) {
      EXPECT_EQ(bits((*a.gyro_bias_rmse_rad_s)(i)), bits((*b.gyro_bias_rmse_rad_s)(i)));
    }
  }
  const double est::RunMetrics::*fields[] = {&est::RunMetrics::total_error_rmse_deg,
                                             &est::RunMetrics::total_error_motion_rmse_deg,
                                             &est::RunMetrics::total_error_late_rmse_deg,
                                             &est::RunMetrics::heading_error_rmse_deg,
                                             &est::RunMetrics::heading_error_motion_rmse_deg,
                                             &est::RunMetrics::heading_error_late_rmse_deg,
                                             &est::RunMetrics::inclination_error_rmse_deg,
                                             &est::RunMetrics::inclination_error_motion_rmse_deg,
                                             &est::RunMetrics::inclination_error_late_rmse_deg,
                                             &est::RunMetrics::total_error_max_deg,
                                             &est::RunMetrics::total_error_final_deg,
                                             &est::RunMetrics::yaw_error_rmse_deg,
                                             &est::RunMetrics::pitch_error_rmse_deg,
                                             &est::RunMetrics::motion_end_time_s};
  for (const auto f : fields) {
    // NaN travels as NULL and returns as the canonical quiet NaN: compare NaN-ness, else bits.
    if (std::isnan(a.*f)) {
      EXPECT_TRUE(std::isnan(b.*f));
    } else {
      EXPECT_EQ(bits(a.*f), bits(b.*f));
    }
  }
  EXPECT_EQ(a.settling_status, b.settling_status);
  EXPECT_EQ(a.settling_time_s, b.settling_time_s);
  ASSERT_EQ(a.container_acceleration.has_value(), b.container_acceleration.has_value());
  if (a.container_acceleration) {
    EXPECT_EQ(a.container_acceleration->samples, b.container_acceleration->samples);
    EXPECT_EQ(bits(a.container_acceleration->norm_rmse_mps2),
              bits(b.container_acceleration->norm_rmse_mps2));
    for (int i = 0; i < 3; ++i) {
      EXPECT_EQ(bits(a.container_acceleration->rmse_mps2(i)),
                bits(b.container_acceleration->rmse_mps2(i)));
    }
  }
}

TEST(MetricRows, EveryFieldHasAUniquelyNamedRowWithAUnit) {
  est::RunMetrics m = computed_metrics();
  m.container_acceleration = est::ContainerAccelerationError{Vec3(0.1, 0.2, 0.3), 0.4, 500};
  m.settling_status = est::SettlingStatus::kSettled;
  m.settling_time_s = 12.5;
  const auto rows = metric_rows(m);
  std::set<std::string> names;
  for (const auto& r : rows) {
    EXPECT_TRUE(names.insert(r.name).second) << r.name;
    EXPECT_FALSE(r.unit.empty()) << r.name;
  }
  EXPECT_EQ(rows.size(), 31u);  // 3 counts, 4 + 3 RMSEs, 14 scalars, 2 settling, 5 container
  for (const char* n : {"q_rmse_w", "q_rmse_x", "q_rmse_y", "q_rmse_z", "gyro_bias_rmse_x",
                        "total_error_late_rmse_deg", "settling_status", "container_acc_rmse_d"}) {
    EXPECT_TRUE(names.count(n)) << n;
  }
}

TEST(MetricRows, RoundTripThroughTheDatabaseIsExact) {
  test::TempDir dir;
  est::RunMetrics with_all = computed_metrics();
  with_all.container_acceleration = est::ContainerAccelerationError{Vec3(0.1, 0.2, 0.3), 0.4, 9};
  with_all.settling_status = est::SettlingStatus::kSettled;
  with_all.settling_time_s = 3.25;
  est::RunMetrics sparse = with_all;
  sparse.gyro_bias_rmse_rad_s.reset();
  sparse.container_acceleration.reset();
  sparse.settling_status = est::SettlingStatus::kNoMotion;
  sparse.settling_time_s.reset();
  sparse.motion_end_time_s = std::nan("");
  sparse.total_error_late_rmse_deg = std::nan("");

  Store store(dir.file("m.db"), test::test_options());
  const auto c = store.create_campaign(test::sample_campaign(), test::sample_runs(1));
  const RunId run = c.run_ids[0];
  store.mark_run_started(run, test::sample_devices());
  const auto bytes = test::recording_bytes(1000);
  store.store_recording(run, NewRecording{.bytes = bytes});
  for (const est::RunMetrics* m : {&with_all, &sparse}) {
    NewAnalysis a = test::sample_analysis("eskf", "paper", 0);
    a.metrics = metric_rows(*m);
    store.store_analysis(run, a);
  }
  const auto analyses = store.load_analyses(run);
  ASSERT_EQ(analyses.size(), 2u);
  expect_same(with_all, run_metrics_from_rows(analyses[0].metrics));
  expect_same(sparse, run_metrics_from_rows(analyses[1].metrics));
  EXPECT_EQ(test::count_rows(store.database(),
                             "SELECT count(*) FROM metrics WHERE value IS NULL AND analysis_id = " +
                                 std::to_string(analyses[1].id)),
            2);
  test::expect_consistent(dir.file("m.db"));
}

TEST(MetricRows, MissingRequiredMetricIsNamed) {
  auto rows = metric_rows(computed_metrics());
  std::erase_if(rows, [](const MetricValue& r) { return r.name == "yaw_error_rmse_deg"; });
  try {
    run_metrics_from_rows(rows);
    FAIL();
  } catch (const std::invalid_argument& e) {
    EXPECT_NE(std::string(e.what()).find("yaw_error_rmse_deg"), std::string::npos);
  }
}

TEST(MetricRows, DiagnosticsJsonNamesFlags) {
  est::Diagnostics d;
  d.acc_samples = 5;
  d.raise(est::kFlagAccRejected | est::kFlagGyroSaturated | (1u << 30));
  const auto j = diagnostics_json(d);
  EXPECT_EQ(j.at("acc_samples"), 5);
  EXPECT_EQ(j.at("sticky_flag_names"),
            nlohmann::json::array({"gyro_saturated", "acc_rejected", "bit30"}));
}

}  // namespace
}  // namespace imurig::db
