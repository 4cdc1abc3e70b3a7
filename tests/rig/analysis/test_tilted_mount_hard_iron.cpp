// The hard and soft iron of a one-axis rotation fitted in the plane of the magnetometer's own
// circle (rig/analysis/hard_iron.hpp), with the sensor mounted 0–5° off the table axis at several
// mounting headings, at 18 and 270 °/s: the heading error the calibration leaves, evaluated on the
// noise-free field the sensor sees along the true attitude, is the fit's noise floor on `paper`;
// on `realistic` (hard and soft iron, magnetometer timing) the offset perpendicular to the axis is
// recovered; a plane that disagrees with the gyro axis is flagged.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <string>

#include "rig/analysis/pipeline.hpp"
#include "rig/sim/sim_profiles.hpp"
#include "rig/sim/simulated_run.hpp"

namespace imurig::analysis {
namespace {

struct Case {
  sim::SimProfile profile;
  double tilt_deg;
  double tilt_heading_deg;  // direction of the tilt axis in the table plane
  double rate_dps;
};

sim::SimConfig tilted_config(const Case& c) {
  sim::SimConfig config = sim::make_sim_config(c.profile);
  const Vec3 tilt_axis(std::cos(c.tilt_heading_deg * kDegToRad),
                       std::sin(c.tilt_heading_deg * kDegToRad), 0.0);
  config.world.q_table_sensor =
      Quat(Eigen::AngleAxisd(c.tilt_deg * kDegToRad, tilt_axis)) * sim::chip_up_mounting();
  return config;
}

sim::SimulatedRun simulate(const Case& c, sim::SimConfig& config, std::uint64_t seed = 7) {
  // The paper's Table 4 runs at these rates (sequences/table4.toml): 13 turns at 18 °/s, 180 at
  // 270 °/s, about 10,000 magnetometer samples each; the centre's standard error with 0.3 µT of
  // noise is then 0.004 µT, 0.02° of heading on the 9.4 µT horizontal field.
  const double revolutions = c.rate_dps < 100.0 ? 13.0 : 180.0;
  config.record_s = 10.0 + revolutions * 360.0 / c.rate_dps + 8.0;
  const sim::ScriptedProfile profile(
      {sim::ProfilePhase::rest(10.0),
       sim::ProfilePhase::revolutions_at(c.rate_dps * kDegToRad, revolutions)},
      config.table_accel_rad_s2);
  return sim::simulate_run(config, profile, seed);
}

// RMS over the motion samples of the heading of the calibrated noise-free field (the field the
// sensor sees along the true attitude through the profile's soft and hard iron) against the
// true field's heading, degrees.
struct HeadingErrorLeft {
  double rms_deg = 0.0;
  double mean_deg = 0.0;  // the constant part
};
double heading_error_left_deg(const sim::SimulatedRun& run, const sim::SimConfig& config,
                              const HardIronEstimate& h);
HeadingErrorLeft heading_error_split(const sim::SimulatedRun& run, const sim::SimConfig& config,
                                     const HardIronEstimate& h);

double heading_error_left_deg(const sim::SimulatedRun& run, const sim::SimConfig& config,
                              const HardIronEstimate& h) {
  return heading_error_split(run, config, h).rms_deg;
}

HeadingErrorLeft heading_error_split(const sim::SimulatedRun& run, const sim::SimConfig& config,
                                     const HardIronEstimate& h) {
  const Vec3 b0 = config.world.b0_world_uT;
  const double true_heading = std::atan2(b0.y(), b0.x());
  double sum_sq = 0.0;
  double sum = 0.0;
  std::size_t n = 0;
  for (const sim::TruthSample& t : run.truth) {
    if (!t.in_motion) continue;
    const Vec3 seen =
        config.imu.mag.soft_iron * (t.q_wb.conjugate() * b0) + config.imu.mag.hard_iron_uT;
    const Vec3 world = t.q_wb * (h.correction * (seen - h.offset_uT));
    const double e = std::remainder(std::atan2(world.y(), world.x()) - true_heading, 2.0 * kPi);
    sum_sq += e * e;
    sum += e;
    ++n;
  }
  const double count = static_cast<double>(n);
  return {std::sqrt(sum_sq / count) * kRadToDeg, sum / count * kRadToDeg};
}

// The bound is the fit's noise floor, not a target met with margin: the circle's axis comes from
// the magnetometer's own plane, whose tilt has a standard error of 0.025° here (0.3 µT of noise,
// 10,400 samples), and a tilt ε moves the in-plane centre by B_v·ε (18.5 µT × 0.025° = 0.008 µT),
// a heading error of 0.035° RMS on the 9.4 µT horizontal field at one standard error. The worst
// of the 18 cases was 0.047–0.107° for each of the seeds 1–9 (docs/calibration.md, "The plane").
// The x-y circle of before left B_v·sin(tilt) in the offset: 0.48 µT, about 2° RMS, at 1.5°.
constexpr double kPaperBoundDeg = 0.12;

TEST(TiltedMountHardIron, PaperProfileLeavesOnlyTheNoiseFloorOfTheFit) {
  double worst_deg = 0.0;
  for (const double tilt : {0.0, 1.5, 5.0}) {
    for (const double heading : {0.0, 70.0, 235.0}) {
      for (const double rate : {18.0, 270.0}) {
        const Case c{sim::SimProfile::kPaper, tilt, heading, rate};
        SCOPED_TRACE("tilt " + std::to_string(tilt) + "° toward " + std::to_string(heading) +
                     "°, " + std::to_string(rate) + " °/s");
        sim::SimConfig config = tilted_config(c);
        const sim::SimulatedRun run = simulate(c, config);
        ImuRecording rec = run.recording;
        const CalibrationResult cal = calibrate_recording(rec, std::nullopt, PipelineOptions{});
        ASSERT_TRUE(cal.hard_iron.applied) << cal.hard_iron.reason;
        const double left_deg = heading_error_left_deg(run, config, cal.hard_iron);
        worst_deg = std::max(worst_deg, left_deg);
        EXPECT_LE(left_deg, kPaperBoundDeg)
            << "model " << est::to_string(cal.hard_iron.calibration.model);
        // The circle's axis is the table axis, and the table is level.
        const Vec3 table_axis_s = config.world.q_table_sensor.conjugate() * Vec3::UnitZ();
        EXPECT_LT(
            std::acos(std::min(1.0, std::abs(cal.hard_iron.plane_normal_s.dot(table_axis_s)))) *
                kRadToDeg,
            0.3);
        EXPECT_LT(cal.hard_iron.normal_to_gyro_axis_deg, 0.3);
        EXPECT_LT(cal.hard_iron.normal_to_gravity_deg, 0.3);
        EXPECT_TRUE(cal.hard_iron.plane_warning.empty()) << cal.hard_iron.plane_warning;
        EXPECT_EQ(cal.records.at(1).status, db::CalibrationStatus::kOk);
        EXPECT_TRUE(cal.records.at(1).value.contains("unobserved"));
      }
    }
  }
  std::printf("paper profile, tilts 0-5 deg, 18 and 270 deg/s: worst heading error left %.3f deg\n",
              worst_deg);
}

TEST(TiltedMountHardIron, RealisticProfileRecoversTheOffsetPerpendicularToTheAxis) {
  for (const double tilt : {0.0, 3.0}) {
    for (const double rate : {18.0, 270.0}) {
      const Case c{sim::SimProfile::kRealistic, tilt, 40.0, rate};
      SCOPED_TRACE("tilt " + std::to_string(tilt) + "°, " + std::to_string(rate) + " °/s");
      sim::SimConfig config = tilted_config(c);
      const sim::SimulatedRun run = simulate(c, config);
      ImuRecording rec = run.recording;
      const CalibrationResult cal = calibrate_recording(rec, std::nullopt, PipelineOptions{});
      ASSERT_TRUE(cal.hard_iron.applied) << cal.hard_iron.reason;
      const HardIronEstimate& h = cal.hard_iron;
      // What one axis can see of the soft iron A and hard iron b: the circle's centre is
      // b + A·(B_axial n_world) off the axis; its component along the normal stays.
      const Vec3 n = h.plane_normal_s;
      const Vec3 b0 = config.world.b0_world_uT;
      const Vec3 axial_field_s = config.world.q_table_sensor.conjugate() * Vec3(0, 0, b0.z());
      const Vec3 centre = config.imu.mag.hard_iron_uT + config.imu.mag.soft_iron * axial_field_s;
      const Vec3 expected = centre - n * n.dot(centre);
      EXPECT_LT((h.offset_uT - expected).norm(), 0.15)
          << h.offset_uT.transpose() << " vs " << expected.transpose();
      EXPECT_TRUE(h.plane_warning.empty()) << h.plane_warning;
      const HeadingErrorLeft left = heading_error_split(run, config, h);
      std::printf(
          "realistic tilt %.1f° %.0f °/s: model %s, heading error left %.3f° RMS, of it "
          "%.3f° constant\n",
          tilt, rate, std::string(est::to_string(h.calibration.model)).c_str(), left.rms_deg,
          left.mean_deg);
    }
  }
}

TEST(TiltedMountHardIron, APlaneAwayFromTheGyroAxisIsFlagged) {
  const Case c{sim::SimProfile::kPaper, 0.0, 0.0, 90.0};
  sim::SimConfig config = tilted_config(c);
  const sim::SimulatedRun run = simulate(c, config);
  const ImuRecording& rec = run.recording;
  const std::int64_t start = rec.gyr.front().t_ns + s_to_ns(11.0);
  const std::int64_t end = rec.gyr.front().t_ns + s_to_ns(17.0);
  // The gyro claims a rotation about an axis 4° off the real one.
  const Vec3 table_axis_s = config.world.q_table_sensor.conjugate() * Vec3::UnitZ();
  const Vec3 wrong_axis = Quat(Eigen::AngleAxisd(4.0 * kDegToRad, Vec3::UnitX())) * table_axis_s;
  const HardIronEstimate h = estimate_hard_iron_in_plane(rec, start, end, wrong_axis, std::nullopt);
  ASSERT_TRUE(h.applied) << h.reason;
  EXPECT_NEAR(h.normal_to_gyro_axis_deg, 4.0, 0.3);
  EXPECT_NE(h.plane_warning.find("from the gyro's rotation axis"), std::string::npos)
      << h.plane_warning;
}

}  // namespace
}  // namespace imurig::analysis
