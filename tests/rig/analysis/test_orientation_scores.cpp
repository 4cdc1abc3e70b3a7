// BROAD's metric (rig/analysis/orientation_scores.hpp) on hand-computed cases: a constant error
// e = q_z(a) ⊗ q_x(b) in the world frame splits exactly into heading a and inclination b, with the
// total 2·acos(cos(a/2)·cos(b/2)).
#include <gtest/gtest.h>

#include <limits>

#include <cmath>
#include <filesystem>
#include <fstream>
#include <vector>

#include "rig/analysis/orientation_scores.hpp"
#include "tests/support/error_text.hpp"
#include "tests/support/rig_cli.hpp"

namespace imurig::analysis {
namespace {

Quat rotation_about(const Vec3& axis, double angle_deg) {
  return Quat(Eigen::AngleAxisd(angle_deg * kDegToRad, axis.normalized()));
}

// A truth that tumbles (so nothing depends on one attitude) and an estimate with the world-frame
// error `e`: q_est = e ⊗ q_true.
void make_error_pair(const Quat& e, std::vector<TimedAttitude>& est,
                     std::vector<TimedAttitude>& truth) {
  for (int i = 0; i < 200; ++i) {
    const double t = 0.01 * i;
    const Quat q = rotation_about(Vec3(1.0, 2.0, -0.5), 37.0 * t) *
                   rotation_about(Vec3(0.3, -1.0, 0.2), 80.0 * t);
    truth.push_back({t, q, true});
    est.push_back({t, e * q, true});
  }
}

TEST(OrientationScores, ConstantErrorSplitsExactlyIntoHeadingAndInclination) {
  const double a = 7.0;
  const double b = 3.0;
  std::vector<TimedAttitude> est;
  std::vector<TimedAttitude> truth;
  make_error_pair(rotation_about(Vec3::UnitZ(), a) * rotation_about(Vec3::UnitX(), b), est, truth);
  const OrientationScores s = score_orientation(est, truth);
  EXPECT_NEAR(s.heading_deg, a, 1e-9);
  EXPECT_NEAR(s.inclination_deg, b, 1e-9);
  const double total =
      2.0 * std::acos(std::cos(0.5 * a * kDegToRad) * std::cos(0.5 * b * kDegToRad)) * kRadToDeg;
  EXPECT_NEAR(s.total_deg, total, 1e-9);
  EXPECT_EQ(s.scored, 200u);
  EXPECT_EQ(s.unmatched, 0u);
}

TEST(OrientationScores, PureHeadingAndPureTiltErrors) {
  for (const auto& [axis, heading, inclination] :
       {std::tuple{Vec3::UnitZ(), 10.0, 0.0}, std::tuple{Vec3::UnitY(), 0.0, 10.0}}) {
    std::vector<TimedAttitude> est;
    std::vector<TimedAttitude> truth;
    make_error_pair(rotation_about(axis, 10.0), est, truth);
    const OrientationScores s = score_orientation(est, truth);
    EXPECT_NEAR(s.total_deg, 10.0, 1e-9);
    EXPECT_NEAR(s.heading_deg, heading, 1e-9);
    EXPECT_NEAR(s.inclination_deg, inclination, 1e-9);
  }
}

TEST(OrientationScores, TheSignOfAQuaternionDoesNotMatter) {
  std::vector<TimedAttitude> est;
  std::vector<TimedAttitude> truth;
  make_error_pair(rotation_about(Vec3::UnitZ(), 4.0), est, truth);
  for (TimedAttitude& s : est) s.q.coeffs() = -s.q.coeffs();
  EXPECT_NEAR(score_orientation(est, truth).total_deg, 4.0, 1e-9);
}

TEST(OrientationScores, HeadingOffsetIsRemovedOnlyWhenAsked) {
  std::vector<TimedAttitude> est;
  std::vector<TimedAttitude> truth;
  make_error_pair(rotation_about(Vec3::UnitZ(), 7.0) * rotation_about(Vec3::UnitX(), 3.0), est,
                  truth);
  ScoreOptions o;
  o.remove_heading_offset = true;
  const OrientationScores s = score_orientation(est, truth, o);
  EXPECT_NEAR(s.heading_offset_deg, 7.0, 1e-9);
  EXPECT_NEAR(s.heading_deg, 0.0, 1e-9);
  EXPECT_NEAR(s.inclination_deg, 3.0, 1e-9);
  EXPECT_NEAR(s.total_deg, 3.0, 1e-9);
}

TEST(OrientationScores, OnlyMovingFiniteMatchedSamplesAreScored) {
  std::vector<TimedAttitude> est;
  std::vector<TimedAttitude> truth;
  make_error_pair(rotation_about(Vec3::UnitZ(), 2.0), est, truth);
  // Rest samples with a large error, an occluded truth sample and a late estimate.
  for (int i = 0; i < 50; ++i) {
    truth[i].moving = false;
    est[i].q = rotation_about(Vec3::UnitX(), 90.0) * truth[i].q;
  }
  const double nan = std::numeric_limits<double>::quiet_NaN();
  truth[100].q = Quat(nan, nan, nan, nan);
  est[150].t_s += 0.004;  // 4 ms late: outside the 1 ms tolerance, its neighbours are nearer
  ScoreOptions o;
  OrientationScores s = score_orientation(est, truth, o);
  EXPECT_NEAR(s.total_deg, 2.0, 1e-9);
  EXPECT_EQ(s.scored, 200u - 50u - 1u - 1u);
  EXPECT_EQ(s.unmatched, 1u);
  o.moving_only = false;
  s = score_orientation(est, truth, o);
  EXPECT_GT(s.total_deg, 30.0);
  o.moving_only = true;
  o.tolerance_s = 0.0;
  for (TimedAttitude& e : est) e.t_s += 0.0005;
  EXPECT_THROW(score_orientation(est, truth, o), std::runtime_error);
}

TEST(OrientationScores, CsvErrorsNameFileAndLine) {
  const std::filesystem::path dir = test::scratch_dir("orientation_scores");
  const std::filesystem::path f = dir / "truth.csv";
  {
    std::ofstream out(f);
    out << "t_s,qw,qx,qy,qz,moving\n0,1,0,0,0,1\n0.01,nan,nan,nan,nan,0\n0.02,1,0,x,0,1\n";
  }
  const std::string e = test::error_of([&] { read_attitude_csv(f); });
  EXPECT_NE(e.find("truth.csv:4"), std::string::npos) << e;
  EXPECT_NE(e.find("qy"), std::string::npos) << e;
  {
    std::ofstream out(f);
    out << "t_s,qw,qx,qy,qz,moving\n0,1,0,0,0,1\n0.01,nan,nan,nan,nan,0\n";
  }
  const AttitudeSeries s = read_attitude_csv(f);
  ASSERT_EQ(s.samples.size(), 2u);
  EXPECT_TRUE(s.has_moving);
  EXPECT_FALSE(s.samples[1].moving);
  std::filesystem::remove_all(dir);
}

}  // namespace
}  // namespace imurig::analysis
