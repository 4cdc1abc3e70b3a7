// The pure analysis pipeline (rig/analysis/pipeline.hpp) on a recording made by the simulated
// module and the world's exact truth: the same metrics as the study's direct chain
// (run_estimators + compute_run_metrics), independent of the thread count, and clear refusals.
#include <gtest/gtest.h>

#include <algorithm>
#include <string>

#include "db/metric_rows.hpp"
#include "rig/analysis/pipeline.hpp"
#include "rig/analysis/run_estimators.hpp"
#include "tests/rig/analysis/stored_run_fixture.hpp"
#include "tests/support/error_text.hpp"

namespace imurig::analysis {
namespace {

using ::imurig::test::error_of;

using testing::turning_recording;

const module::DecodedRecording& decoded() {
  static const module::DecodedRecording d = module::decode_recording(turning_recording().bytes);
  return d;
}

PipelineOptions fast_options(unsigned threads = 2) {
  PipelineOptions o;
  o.threads = threads;
  return o;
}

TEST(Pipeline, FixtureIsARealTurningRecording) {
  const testing::SimulatedRecording& rec = turning_recording();
  const module::DecodedRecording& d = decoded();
  ASSERT_TRUE(d.report.complete());
  EXPECT_NEAR(static_cast<double>(d.imu.gyr.size()), testing::kTurningRecordS * 100.0, 2.0);
  EXPECT_EQ(rec.truth.size(), d.imu.gyr.size());
  const auto moving = std::count_if(rec.truth.begin(), rec.truth.end(),
                                    [](const est::TruthSample& t) { return t.in_motion; });
  // Two revolutions at 90 °/s under 180 °/s²: 8 s cruise-equivalent plus one 0.5 s ramp.
  EXPECT_NEAR(static_cast<double>(moving), 850.0, 5.0);
}

TEST(Pipeline, EqualsTheDirectEstimatorAndMetricsChain) {
  const testing::SimulatedRecording& rec = turning_recording();
  const PipelineResult r = analyse_recording(decoded(), rec.truth, rec.b0_world_uT, fast_options());
  const CalibrationResult& c = r.calibration;
  ASSERT_EQ(r.analyses.size(), est::estimator_names().size() * 2);

  // The calibration found the rest (40 s of profile rest minus the module's boot, minus the 1 s
  // margin before the first ramp) and the
  // circle of the horizontal field, |B_h| = √(5² + 8²) µT.
  EXPECT_NEAR(c.rest_window_s, 40.0 - rec.record_start_world_s - 1.0, 0.3);
  ASSERT_TRUE(c.hard_iron.applied) << c.hard_iron.reason;
  EXPECT_NEAR(c.hard_iron.radius_uT, std::hypot(5.0, 8.0), 0.1);
  EXPECT_LT(c.hard_iron.offset_uT.norm(), 0.2);  // the paper profile has no hard iron
  EXPECT_TRUE(c.gyro_bias.ok()) << c.gyro_bias.message;
  EXPECT_EQ(c.b0_source, B0Source::kTruth);
  EXPECT_EQ(c.b0_world_uT, rec.b0_world_uT);
  ASSERT_EQ(c.records.size(), 2u);
  EXPECT_EQ(c.records[0].kind, "gyro_bias");
  EXPECT_EQ(c.records[1].kind, "mag_hard_iron");
  EXPECT_EQ(r.options.at("b0_source"), "truth");

  // The direct chain of the simulation study on the same data.
  ImuRecording imu = decoded().imu;
  remove_hard_iron(imu, c.hard_iron);
  EstimatorRunConfig config;
  config.setup.b0_world_uT = rec.b0_world_uT;
  config.init_window_s = c.rest_window_s;
  const std::vector<EstimatorRun> runs = run_estimators(imu, config);
  ASSERT_EQ(runs.size(), r.analyses.size());
  for (std::size_t i = 0; i < runs.size(); ++i) {
    SCOPED_TRACE(runs[i].estimator + "/" + std::string(to_string(runs[i].init)));
    EXPECT_EQ(r.analyses[i].estimator, runs[i].estimator);
    EXPECT_EQ(r.analyses[i].init, runs[i].init);
    const est::RunMetrics direct = est::compute_run_metrics(rec.truth, runs[i].estimates);
    EXPECT_EQ(db::metric_rows(r.analyses[i].metrics), db::metric_rows(direct));
    EXPECT_EQ(r.analyses[i].params_fingerprint,
              est::params_fingerprint(runs[i].estimator, config.setup));
    EXPECT_EQ(r.analyses[i].diagnostics.sticky_flags, runs[i].diagnostics.sticky_flags);
    EXPECT_EQ(r.analyses[i].params.at("gyro_range").is_number(), true);
  }

  // The best filter tracks the turning sensor closely.
  double best = 1e9;
  std::string best_name;
  for (const EstimatorAnalysis& a : r.analyses) {
    if (a.metrics.total_error_rmse_deg < best) {
      best = a.metrics.total_error_rmse_deg;
      best_name = a.estimator + "/" + std::string(to_string(a.init));
    }
  }
  // Measured: eskf-lever/aligned 0.223° (eskf/aligned 0.296°, pcf/aligned 0.724°); rcf, the
  // filter for arbitrary motion, may do as well here.
  EXPECT_LT(best, 0.4) << best_name;
  EXPECT_TRUE(best_name.rfind("eskf", 0) == 0 || best_name.rfind("rcf", 0) == 0) << best_name;
}

TEST(Pipeline, ResultsDoNotDependOnTheThreadCount) {
  const testing::SimulatedRecording& rec = turning_recording();
  PipelineOptions one = fast_options(1);
  one.estimators = {"pcf", "eskf"};
  PipelineOptions three = one;
  three.threads = 3;
  three.keep_estimates = true;
  const PipelineResult a = analyse_recording(decoded(), rec.truth, rec.b0_world_uT, one);
  const PipelineResult b = analyse_recording(decoded(), rec.truth, rec.b0_world_uT, three);
  ASSERT_EQ(a.analyses.size(), 4u);
  ASSERT_EQ(b.analyses.size(), 4u);
  for (std::size_t i = 0; i < a.analyses.size(); ++i) {
    EXPECT_EQ(db::metric_rows(a.analyses[i].metrics), db::metric_rows(b.analyses[i].metrics));
    EXPECT_TRUE(a.analyses[i].estimates.empty());
    EXPECT_EQ(b.analyses[i].estimates.size(), rec.truth.size());
  }
  EXPECT_EQ(a.options, b.options);
}

TEST(Pipeline, ReferenceFieldFromTheRestWithoutATruthField) {
  const testing::SimulatedRecording& rec = turning_recording();
  PipelineOptions o = fast_options();
  o.estimators = {"eskf"};
  o.init_modes = {est::InitMode::kAligned};
  const PipelineResult r = analyse_recording(decoded(), rec.truth, std::nullopt, o);
  const Vec3 b0 = r.calibration.b0_world_uT;
  EXPECT_EQ(r.calibration.b0_source, B0Source::kRest);
  EXPECT_EQ(r.options.at("b0_source"), "rest");
  // Magnetic-north NED: [|B_h|, 0, B_v] of the world's [5, 8, 18.5] µT.
  EXPECT_NEAR(b0.x(), std::hypot(5.0, 8.0), 0.2);
  EXPECT_EQ(b0.y(), 0.0);
  EXPECT_NEAR(b0.z(), 18.5, 0.2);

  o.b0_world_uT = Vec3(1.0, 2.0, 3.0);
  const PipelineResult given = analyse_recording(decoded(), rec.truth, rec.b0_world_uT, o);
  EXPECT_EQ(given.calibration.b0_source, B0Source::kGiven);
  EXPECT_EQ(given.calibration.b0_world_uT, Vec3(1.0, 2.0, 3.0));
}

TEST(Pipeline, TruthMustMatchTheGyroSamples) {
  const testing::SimulatedRecording& rec = turning_recording();
  std::vector<est::TruthSample> short_truth(rec.truth.begin(), rec.truth.end() - 1);
  EXPECT_NE(error_of([&] {
              analyse_recording(decoded(), short_truth, rec.b0_world_uT, fast_options());
            }).find("samples for a recording of"),
            std::string::npos);
  std::vector<est::TruthSample> shifted = rec.truth;
  shifted[5].t_ns += 1;
  const std::string e =
      error_of([&] { analyse_recording(decoded(), shifted, rec.b0_world_uT, fast_options()); });
  EXPECT_NE(e.find("truth sample 5"), std::string::npos) << e;
  EXPECT_THROW(analyse_recording(decoded(), shifted, rec.b0_world_uT, fast_options()),
               PipelineError);
}

TEST(Pipeline, UnknownEstimatorOrParameterIsRefusedBeforeAnyWork) {
  const testing::SimulatedRecording& rec = turning_recording();
  PipelineOptions o = fast_options();
  o.estimators = {"kalman"};
  std::string e = error_of([&] { analyse_recording(decoded(), rec.truth, std::nullopt, o); });
  EXPECT_NE(e.find("unknown estimator 'kalman'"), std::string::npos) << e;
  o.estimators = {};
  o.overrides = {{"eskf.nope", "1"}};
  e = error_of([&] { analyse_recording(decoded(), rec.truth, std::nullopt, o); });
  EXPECT_NE(e.find("nope"), std::string::npos) << e;
  EXPECT_NE(e.find("eskf"), std::string::npos) << e;
}

TEST(Pipeline, ARecordingThatStartsInMotionStartsFromItsFirstSamples) {
  ImuRecording imu = decoded().imu;
  const std::int64_t cut = turning_recording().truth[4100].t_ns;  // inside the rotation
  auto before = [cut](const TriadSample& s) { return s.t_ns < cut; };
  imu.gyr.erase(std::remove_if(imu.gyr.begin(), imu.gyr.end(), before), imu.gyr.end());
  imu.acc.erase(std::remove_if(imu.acc.begin(), imu.acc.end(), before), imu.acc.end());
  imu.mag.erase(std::remove_if(imu.mag.begin(), imu.mag.end(), before), imu.mag.end());
  const CalibrationResult c = calibrate_recording(imu, std::nullopt, fast_options());
  EXPECT_TRUE(c.starts_in_motion);
  EXPECT_EQ(c.rest_window_s, 0.0);
  // Two samples of each sensor: the q-method's weights need two.
  EXPECT_GT(c.init_window_s, 0.0);
  EXPECT_LT(c.init_window_s, 0.1);
  // The bias comes from the quietest still window (the rest after the rotation), not from the
  // first samples in motion: the paper profile's bias is below 1 °/s per axis.
  EXPECT_TRUE(c.gyro_bias.ok()) << c.gyro_bias.message;
  EXPECT_LT(c.gyro_bias.gyro_bias_rad_s.cwiseAbs().maxCoeff(), 1.0 * kDegToRad);
}

TEST(Pipeline, TruthReferenceFieldIsReadFromTheSummary) {
  EXPECT_FALSE(truth_reference_field(nlohmann::json::object()));
  EXPECT_EQ(*truth_reference_field({{"b0_world_uT", {5.0, 8.0, 18.5}}}), Vec3(5.0, 8.0, 18.5));
  EXPECT_THROW(truth_reference_field({{"b0_world_uT", {5.0, 8.0}}}), PipelineError);
  EXPECT_THROW(truth_reference_field({{"b0_world_uT", "north"}}), PipelineError);
}

TEST(Pipeline, ParamsJsonHasNumbersAndArrays) {
  const nlohmann::json p = params_json("pcf", est::EstimatorSetup{});
  EXPECT_EQ(p.at("kp"), 3.6);
  ASSERT_TRUE(p.at("b0").is_array());
  EXPECT_EQ(p.at("b0"), nlohmann::json({5.0, 8.0, 18.5}));
}

}  // namespace
}  // namespace imurig::analysis
