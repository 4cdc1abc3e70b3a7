// The paper's simulation study, scored as the foundation issue demands: `paper` profile, seeds
// 1–5, worst seed, `aligned` init. The best estimator (eskf-lever, the rig's reference filter)
// must keep motion-phase inclination and heading RMS ≤ 0.5° at 18–270 °/s and ≤ 1.0° at 360 °/s,
// and settle below 1° within 10 s after the table stops; eskf-adaptive must at least halve the
// plain eskf's motion-phase total RMS at 180 and 270 °/s.
#include <gtest/gtest.h>

#include <algorithm>
#include <map>
#include <string>
#include <vector>

#include "rig/analysis/study.hpp"

namespace imurig::analysis {
namespace {

struct Worst {
  double heading_motion = 0.0;
  double inclination_motion = 0.0;
  double total_motion = 0.0;
  double settling = 0.0;
  bool all_settled = true;
};

// Worst over seeds 1–5 of each estimator in one scenario (each test process computes only what
// it checks: ctest runs every test in its own process).
std::map<std::string, Worst> worst_over_seeds(int scenario, std::vector<std::string> estimators) {
  StudyConfig config;
  config.scenarios = {scenario};
  config.seeds = {1, 2, 3, 4, 5};
  config.estimators.estimators = std::move(estimators);
  config.estimators.init_modes = {est::InitMode::kAligned};
  std::map<std::string, Worst> out;
  for (const StudyRow& row : run_study(config)) {
    Worst& w = out[row.estimator];
    const est::RunMetrics& m = row.metrics;
    w.heading_motion = std::max(w.heading_motion, m.heading_error_motion_rmse_deg);
    w.inclination_motion = std::max(w.inclination_motion, m.inclination_error_motion_rmse_deg);
    w.total_motion = std::max(w.total_motion, m.total_error_motion_rmse_deg);
    if (m.settling_time_s) {
      w.settling = std::max(w.settling, *m.settling_time_s);
    } else {
      w.all_settled = false;
    }
  }
  return out;
}

class PaperStudy : public ::testing::TestWithParam<int> {};

TEST_P(PaperStudy, BestEstimatorWithinBoundsOnWorstSeed) {
  const int scenario = GetParam();
  const double bound_deg = scenario == 6 ? 1.0 : 0.5;
  const Worst w = worst_over_seeds(scenario, {"eskf-lever"}).at("eskf-lever");
  EXPECT_LE(w.inclination_motion, bound_deg);
  EXPECT_LE(w.heading_motion, bound_deg);
  EXPECT_TRUE(w.all_settled) << "total error never stayed below 1° after the table stopped";
  EXPECT_LE(w.settling, 10.0) << "settling time after the table stops, s";
}

INSTANTIATE_TEST_SUITE_P(Scenarios, PaperStudy, ::testing::Values(1, 2, 3, 4, 5, 6));

TEST(PaperStudyAdaptive, HalvesTheEskfErrorAtHighRates) {
  for (int scenario : {4, 5}) {
    const auto worst = worst_over_seeds(scenario, {"eskf", "eskf-adaptive"});
    const Worst& plain = worst.at("eskf");
    const Worst& adaptive = worst.at("eskf-adaptive");
    EXPECT_LE(adaptive.total_motion, 0.5 * plain.total_motion)
        << "scenario " << scenario << ": eskf " << plain.total_motion << "°, eskf-adaptive "
        << adaptive.total_motion << "°";
  }
}

}  // namespace
}  // namespace imurig::analysis
