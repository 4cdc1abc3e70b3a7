// The truth reconstruction (docs/campaign.md, "Truth on the rig") on simulated runs (simulated
// stage and module, virtual time, `paper` profile plus a 50 ppm module clock error and host timing
// jitter): the reconstructed truth must be within 0.1° of the world's exact truth over the whole
// record at 18–270 °/s, and a stall must be flagged.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>

#include "estimators/quaternion.hpp"
#include "rig/analysis/truth_reconstruction.hpp"
#include "rig/module/recording_decoder.hpp"
#include "tests/rig/campaign/sim_rig_fixture.hpp"

namespace imurig::campaign {
namespace {

using testing::disturbed_rig_config;
using testing::one_run_campaign;
using testing::SimRigFixture;

struct TruthCase {
  const char* name;
  seq::Phase phase;
};

// Worst angle between the reconstructed truth and the world's, over every gyro sample.
double worst_error_deg(SimRigFixture& f, const analysis::ReconstructedTruth& truth) {
  double worst = 0.0;
  for (const est::TruthSample& s : truth.series) {
    const double t_world = f.rig->module_sim().world_time_s_of_module_ns(s.t_ns);
    const Quat exact = f.rig->world().state(t_world).q_wb;
    worst = std::max(worst, attitude_angle(exact, s.q_wb) * kRadToDeg);
  }
  return worst;
}

class TruthAtRate : public ::testing::TestWithParam<TruthCase> {};

TEST_P(TruthAtRate, WithinATenthOfADegreeOfTheWorldOverTheWholeRecord) {
  const TruthCase& c = GetParam();
  SimRigFixture f(c.name, disturbed_rig_config(c.name, 7));
  const seq::Campaign campaign = one_run_campaign(c.name, c.phase, 30.0, 90.0);
  const RunCapture capture = f.record(campaign);
  ASSERT_FALSE(capture.fault) << capture.fault->message;
  ASSERT_TRUE(capture.downloaded);
  const module::DecodedRecording rec = module::decode_recording(capture.recording);
  ASSERT_TRUE(rec.has_header());
  ASSERT_GT(rec.imu.gyr.size(), 8900u);

  analysis::TruthOptions options;
  options.b0_world_uT = f.rig->config().sim.world.b0_world_uT;  // known field, as in simulation
  const analysis::ReconstructedTruth truth = analysis::reconstruct_truth(capture, rec.imu, options);
  EXPECT_TRUE(truth.flags.empty()) << truth.summary().dump();
  EXPECT_EQ(truth.series.size(), rec.imu.gyr.size());
  // The clock fit sees the crystal's 50 ppm, to within what 2 ms of host jitter allows over a
  // 90 s record (the gyro refinement takes out the rest, ramp by ramp).
  EXPECT_NEAR((truth.clock.rate - 1.0) * 1e6, 50.0, 3.0);
  EXPECT_LT(worst_error_deg(f, truth), 0.1) << truth.summary().dump();
}

INSTANTIATE_TEST_SUITE_P(
    Rates, TruthAtRate,
    ::testing::Values(TruthCase{"truth18", seq::Phase::rotate_revolutions(18.0, 2.0)},
                      TruthCase{"truth90", seq::Phase::rotate_revolutions(90.0, 10.0)},
                      TruthCase{"truth270", seq::Phase::rotate_revolutions(270.0, 30.0)},
                      TruthCase{"truth180for", seq::Phase::rotate_for(-180.0, 30.0)}),
    [](const ::testing::TestParamInfo<TruthCase>& p) { return std::string(p.param.name); });

TEST(Truth, WithoutTheGyroRefinementTheHostTimingAloneIsCoarser) {
  SimRigFixture f("truth_nogyro", disturbed_rig_config("truth_nogyro", 3));
  const seq::Campaign campaign =
      one_run_campaign("truth_nogyro", seq::Phase::rotate_revolutions(270.0, 30.0), 30.0, 90.0);
  const RunCapture capture = f.record(campaign);
  ASSERT_FALSE(capture.fault);
  const module::DecodedRecording rec = module::decode_recording(capture.recording);
  analysis::TruthOptions options;
  options.b0_world_uT = f.rig->config().sim.world.b0_world_uT;
  const auto refined = analysis::reconstruct_truth(capture, rec.imu, options);
  options.refine_with_gyro = false;
  const auto host_only = analysis::reconstruct_truth(capture, rec.imu, options);
  // The refinement finds the latency asymmetry of the read-backs and removes it.
  EXPECT_NE(refined.gyro_time_shift_s, 0.0);
  EXPECT_NEAR(refined.gyro_axis_scale, 1.0, 2e-3);
  EXPECT_LE(worst_error_deg(f, refined), worst_error_deg(f, host_only));
}

TEST(Truth, EstimatesMagneticNorthWhenTheFieldIsNotGiven) {
  SimRigFixture f("truth_b0", disturbed_rig_config("truth_b0", 5));
  const seq::Campaign campaign =
      one_run_campaign("truth_b0", seq::Phase::rotate_revolutions(90.0, 5.0), 30.0, 60.0);
  const RunCapture capture = f.record(campaign);
  ASSERT_FALSE(capture.fault);
  const module::DecodedRecording rec = module::decode_recording(capture.recording);
  const auto truth = analysis::reconstruct_truth(capture, rec.imu);
  ASSERT_TRUE(truth.b0_estimated);
  const Vec3 b0 = f.rig->config().sim.world.b0_world_uT;
  EXPECT_NEAR(truth.b0_world_uT.x(), std::hypot(b0.x(), b0.y()), 0.05);
  EXPECT_NEAR(truth.b0_world_uT.y(), 0.0, 1e-12);
  EXPECT_NEAR(truth.b0_world_uT.z(), b0.z(), 0.05);
  // Magnetic north is the world's north turned by the declination atan2(B_e, B_n): the truth's
  // heading differs from the world's by exactly that, its inclination not at all.
  const double declination = std::atan2(b0.y(), b0.x());
  for (std::size_t i = 0; i < truth.series.size(); i += 500) {
    const est::TruthSample& s = truth.series[i];
    const Quat exact =
        f.rig->world().state(f.rig->module_sim().world_time_s_of_module_ns(s.t_ns)).q_wb;
    const Quat in_magnetic_north =
        Quat(std::cos(-declination / 2), 0, 0, std::sin(-declination / 2)) * exact;
    EXPECT_LT(attitude_angle(in_magnetic_north, s.q_wb) * kRadToDeg, 0.1) << i;
  }
}

TEST(Truth, AStallIsFlagged) {
  auto config = disturbed_rig_config("truth_stall", 9);
  config.stage.faults.stall_at_deg = 1000.0;  // part way through 10 revolutions
  SimRigFixture f("truth_stall", config);
  const seq::Campaign campaign =
      one_run_campaign("truth_stall", seq::Phase::rotate_revolutions(90.0, 10.0), 20.0, 80.0);
  const RunCapture capture = f.record(campaign);
  ASSERT_TRUE(capture.fault);
  EXPECT_EQ(capture.fault->kind, RunFault::Kind::kStage);
  // Nothing recorded is lost: the record was closed and downloaded.
  ASSERT_TRUE(capture.downloaded);
  const module::DecodedRecording rec = module::decode_recording(capture.recording);
  const auto truth = analysis::reconstruct_truth(capture, rec.imu);
  EXPECT_NE(std::find(truth.flags.begin(), truth.flags.end(), "readback_deviation"),
            truth.flags.end())
      << truth.summary().dump();
  EXPECT_NE(std::find(truth.flags.begin(), truth.flags.end(), "run_fault"), truth.flags.end());
  EXPECT_GT(truth.max_deviation_deg, 1.0);
}

}  // namespace
}  // namespace imurig::campaign
