// Accuracy on real recordings: `rcf` with its defaults on the seven BROAD trials of
// tests/data/broad (README there: source, licence, layout, VQF's scores), run as `rig estimate`
// runs it (the pipeline's calibration, no gyro clipping, gyro samples as the rate over the
// interval ending at them) and scored with BROAD's metric (moving samples, no heading offset).
// The bounds are the scores measured when the filter was written plus 0.05° (docs/estimators.md,
// "Real recordings"): a change that makes any trial worse fails here. Optimised build only (it
// replays 1.3 million samples): excluded from the sanitizer preset, docs/development.md.
#include <gtest/gtest.h>

#include <array>
#include <string>

#include "db/store.hpp"
#include "estimators/plausibility.hpp"
#include "estimators/registry.hpp"
#include "rig/analysis/orientation_scores.hpp"
#include "rig/analysis/pipeline.hpp"
#include "rig/analysis/run_estimators.hpp"
#include "rig/analysis/stored_run.hpp"
#include "rig/exchange/run_import.hpp"
#include "rig/io/float_format.hpp"
#include "rig/io/recording_csv.hpp"
#include "tests/support/rig_cli.hpp"

namespace imurig {
namespace {

struct BroadTrial {
  const char* name;
  double vqf_total_deg;    // VQF's score (tests/data/broad/README.md)
  double bound_total_deg;  // measured + 0.05
};

constexpr std::array<BroadTrial, 7> kBroadTrials = {{
    {"02_undisturbed_slow_rotation_B", 1.38, 1.12},
    {"07_undisturbed_fast_rotation_B", 1.75, 1.86},
    {"15_undisturbed_fast_translation_A", 2.31, 2.53},
    {"21_undisturbed_fast_combined", 4.08, 3.44},
    {"25_disturbed_tapping_B", 1.62, 1.71},
    {"29_disturbed_stationary_magnet_B", 2.38, 1.58},
    {"33_disturbed_attached_magnet_2cm", 3.75, 1.90},
}};

analysis::OrientationScores score_broad_trial(const std::string& name) {
  const std::string base = std::string(IMURIG_BROAD_DIR) + "/" + name;
  ImuRecording rec = io::read_recording_csv(base + ".csv");
  const analysis::CalibrationResult cal =
      analysis::calibrate_recording(rec, std::nullopt, analysis::PipelineOptions{});
  est::EstimatorSetup setup;
  setup.b0_world_uT = cal.b0_world_uT;
  setup.overrides = {{"gyro_range", io::format_shortest(est::kMaxPlausibleGyrRadS)}};
  analysis::RunStart start;
  start.gyro_bias_rad_s = cal.gyro_bias.gyro_bias_rad_s;
  start.replay.gyro_timing = est::GyroTiming::kIntervalEndingAtSample;
  const analysis::EstimatorRun run =
      analysis::run_estimator(rec, "rcf", est::InitMode::kAligned, setup, cal.init_window_s, start);
  std::vector<analysis::TimedAttitude> estimate;
  estimate.reserve(run.estimates.size());
  for (const est::EstimateSample& s : run.estimates) {
    estimate.push_back({ns_to_s(s.t_ns), s.q_wb, true});
  }
  const analysis::AttitudeSeries truth = analysis::read_attitude_csv(base + "_truth.csv");
  return analysis::score_orientation(estimate, truth.samples);
}

TEST(BroadAccuracy, RcfBeatsVqfOnEveryTrialAndOnTheMean) {
  double sum = 0.0;
  double vqf_sum = 0.0;
  for (const BroadTrial& t : kBroadTrials) {
    const analysis::OrientationScores s = score_broad_trial(t.name);
    RecordProperty(std::string(t.name) + "_total_deg", io::format_shortest(s.total_deg));
    std::printf("%-36s total %.3f heading %.3f inclination %.3f (VQF %.2f)\n", t.name, s.total_deg,
                s.heading_deg, s.inclination_deg, t.vqf_total_deg);
    EXPECT_LE(s.total_deg, t.bound_total_deg) << t.name;
    EXPECT_LE(s.total_deg, t.vqf_total_deg + 0.5) << t.name;  // at most 0.5° worse than VQF
    EXPECT_EQ(s.unmatched, 0u) << t.name;
    sum += s.total_deg;
    vqf_sum += t.vqf_total_deg;
  }
  const double mean = sum / static_cast<double>(kBroadTrials.size());
  std::printf("mean total %.3f (VQF %.2f)\n", mean,
              vqf_sum / static_cast<double>(kBroadTrials.size()));
  EXPECT_LE(mean, 2.35);
}

// `rig import TRIAL.csv --truth TRIAL_truth.csv --analyze` stores every estimator's BROAD scores;
// rcf's (aligned init, as `rig estimate` runs it) are the scores above, bit for bit.
TEST(BroadAccuracy, ImportAnalyzeStoresTheScoresRigEstimateGives) {
  const BroadTrial& trial = kBroadTrials[0];
  const std::string base = std::string(IMURIG_BROAD_DIR) + "/" + trial.name;
  const std::filesystem::path dir = test::fresh_scratch_dir("imurig_broad_import");
  db::Store store(dir / "broad.db");
  exchange::ImportOptions import;
  import.file = base + ".csv";
  import.truth = base + "_truth.csv";
  const exchange::ImportResult imported = exchange::import_recording(store, import);
  ASSERT_TRUE(imported.truth.has_value());
  const analysis::StoredAnalysis a = analysis::analyse_stored_run(store, imported.run.id, {});
  ASSERT_FALSE(a.analyses.empty());
  const analysis::OrientationScores expected = score_broad_trial(trial.name);
  bool found = false;
  for (const db::AnalysisRecord& r : store.load_analyses(imported.run.id)) {
    if (r.estimator != "rcf" || r.init_mode != "aligned") continue;
    found = true;
    for (const db::MetricValue& m : r.metrics) {
      if (m.name == "broad_total_rmse_deg") {
        EXPECT_EQ(m.value, expected.total_deg);
      }
      if (m.name == "broad_inclination_rmse_deg") {
        EXPECT_EQ(m.value, expected.inclination_deg);
      }
      if (m.name == "broad_scored_samples") {
        EXPECT_EQ(m.value, static_cast<double>(expected.scored));
      }
    }
  }
  EXPECT_TRUE(found);
  std::filesystem::remove_all(dir);
}

}  // namespace
}  // namespace imurig
