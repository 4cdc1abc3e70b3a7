// Hard iron from a turntable rotation (paper Fig. 4): the geometric circle fit and its quality
// gates on simulated BNO055 data, and the refusals of data that cannot determine the circle.
//
// "Default noise": the `paper` profile's magnetometer, 0.3 µT white per axis (our assumption, the
// paper gives none), read at 40 Hz, rounded to 1/16 µT; the Earth field B0 = [5, 8, 18.5] µT, so
// the circle's radius is the horizontal field √(5² + 8²) = 9.434 µT; hard iron (12, −7, 20) µT.
// "Full rotation": the paper's scenario 3, 65 turns at 90 °/s (10 400 samples), where the
// centre's standard error is 0.3·√(2/n) = 0.004 µT, so the 0.05 µT requirement has a wide
// margin; a single turn at 90 °/s (160 samples, σ = 0.034 µT) is tested against its own
// reported standard error instead.
#include <gtest/gtest.h>

#include <cmath>
#include <limits>
#include <string>
#include <vector>

#include "estimators/circle_fit.hpp"
#include "estimators/mag_calibration.hpp"
#include "rig/sim/normal.hpp"
#include "test_mag_calibration_support.hpp"

namespace imurig::est {
namespace {

const double kHorizontal = std::hypot(5.0, 8.0);

std::vector<Eigen::Vector2d> arc_points(const Eigen::Vector2d& centre, double radius,
                                        double arc_rad, std::size_t n, double sigma,
                                        std::uint64_t seed) {
  sim::NormalGenerator rng(seed);
  std::vector<Eigen::Vector2d> pts;
  for (std::size_t i = 0; i < n; ++i) {
    const double a = 0.3 + arc_rad * static_cast<double>(i) / static_cast<double>(n - 1);
    pts.emplace_back(centre.x() + radius * std::cos(a) + sigma * rng.standard_normal(),
                     centre.y() + radius * std::sin(a) + sigma * rng.standard_normal());
  }
  return pts;
}

std::vector<Vec3> as_samples(const std::vector<Eigen::Vector2d>& xy, double z = 0.0) {
  std::vector<Vec3> out;
  for (const auto& p : xy) out.emplace_back(p.x(), p.y(), z);
  return out;
}

double centre_error(const MagCalibration& cal) {
  return (cal.hard_iron_uT.head<2>() - test::kHardIron.head<2>()).norm();
}

TEST(MagCalibrationCircle, FullRotationOfThePaperScenarioWithinFiveHundredthsOfAMicrotesla) {
  const sim::SimConfig cfg = test::paper_config_with_iron(test::kHardIron, Mat3::Identity(), 0);
  const std::vector<Vec3> mag = test::rotation_samples(cfg, 90.0, 65.0, 1);
  ASSERT_GT(mag.size(), 10000u);
  MagCalOptions options;
  options.expected_radius_uT = kHorizontal;
  const MagCalibration cal = calibrate_mag(mag, MagFitModel::kCircle, options);
  ASSERT_TRUE(cal.ok()) << cal.message;
  EXPECT_EQ(cal.status, MagCalStatus::kOk);
  EXPECT_TRUE(cal.message.empty());
  EXPECT_LT(centre_error(cal), 0.05);
  EXPECT_NEAR(cal.radius_uT, kHorizontal, 0.02);
  EXPECT_FALSE(cal.z_determined);
  EXPECT_EQ(cal.hard_iron_uT.z(), 0.0);
  EXPECT_EQ(cal.soft_iron, Mat3::Identity());
  // Quality metrics of a full circle.
  const MagQuality& q = cal.quality;
  EXPECT_EQ(q.points, mag.size());
  EXPECT_NEAR(q.arc_rad, 2.0 * kPi, 0.01);
  EXPECT_EQ(q.cells_occupied, 12);
  EXPECT_EQ(q.cells_total, 12);
  EXPECT_NEAR(q.condition_number, 2.0, 0.05);  // JᵀJ = n·diag(½, ½, 1) on a full circle
  // 0.3 µT noise and the 1/16 µT register rounding (LSB/√12 = 0.018 µT).
  EXPECT_NEAR(q.rms_residual_uT, std::hypot(0.3, 0.0625 / std::sqrt(12.0)), 0.01);
  EXPECT_NEAR(q.rms_ratio, q.rms_residual_uT / cal.radius_uT, 1e-12);
  EXPECT_NEAR(q.radius_mismatch, cal.radius_uT / kHorizontal - 1.0, 1e-12);
  const double predicted_sigma = 0.3 * std::sqrt(2.0 / static_cast<double>(mag.size()));
  EXPECT_NEAR(q.hard_iron_sigma_uT.x(), predicted_sigma, 0.2 * predicted_sigma);
  EXPECT_NEAR(q.hard_iron_sigma_uT.y(), predicted_sigma, 0.2 * predicted_sigma);
  EXPECT_TRUE(std::isnan(q.hard_iron_sigma_uT.z()));
  EXPECT_TRUE(q.converged);
  ::testing::Test::RecordProperty("centre_error_uT", std::to_string(centre_error(cal)));
}

TEST(MagCalibrationCircle, ReportedStandardErrorMatchesTheScatterOverSeeds) {
  // One turn at 90 °/s per seed: the centre's error over 20 seeds against the reported σ.
  const sim::SimConfig cfg = test::paper_config_with_iron(test::kHardIron, Mat3::Identity(), 0);
  double sum_sq_error = 0.0;
  double sum_sigma_sq = 0.0;
  const int kSeeds = 20;
  for (int seed = 1; seed <= kSeeds; ++seed) {
    const std::vector<Vec3> mag =
        test::rotation_samples(cfg, 90.0, 1.0, static_cast<std::uint64_t>(seed), 0.5);
    const MagCalibration cal = calibrate_mag(mag, MagFitModel::kCircle);
    ASSERT_TRUE(cal.ok()) << cal.message;
    const Eigen::Vector2d err = cal.hard_iron_uT.head<2>() - test::kHardIron.head<2>();
    EXPECT_LT(err.norm(), 4.0 * cal.quality.hard_iron_sigma_uT.head<2>().norm()) << seed;
    sum_sq_error += err.squaredNorm();
    sum_sigma_sq += cal.quality.hard_iron_sigma_uT.head<2>().squaredNorm();
  }
  // χ² with 40 degrees of freedom: the ratio of the sums is within [0.6, 1.5] at > 99 %.
  const double ratio = sum_sq_error / sum_sigma_sq;
  EXPECT_GT(ratio, 0.6);
  EXPECT_LT(ratio, 1.5);
  ::testing::Test::RecordProperty("error_over_sigma_ratio", std::to_string(ratio));
}

TEST(MagCalibrationCircle, TwentyDegreeArcIsRefusedNotAnswered) {
  // A slow 20° turn of the simulated table (5 °/s: 160 samples) ...
  const sim::SimConfig cfg = test::paper_config_with_iron(test::kHardIron, Mat3::Identity(), 0);
  const std::vector<Vec3> mag = test::rotation_samples(cfg, 5.0, 20.0 / 360.0, 3);
  ASSERT_GT(mag.size(), 100u);
  const MagCalibration cal = calibrate_mag(mag, MagFitModel::kCircle);
  EXPECT_EQ(cal.status, MagCalStatus::kShortArc) << cal.message;
  EXPECT_FALSE(cal.ok());
  EXPECT_NE(cal.message.find("covered arc"), std::string::npos) << cal.message;
  EXPECT_NE(cal.message.find("min_arc_circle_rad"), std::string::npos) << cal.message;
  EXPECT_LT(cal.quality.arc_rad, 40.0 * kDegToRad);
  // ... and a dense synthetic one (4000 points): more points do not make a short arc usable.
  const auto pts = arc_points({12.0, -7.0}, kHorizontal, 20.0 * kDegToRad, 4000, 0.3, 4);
  const MagCalibration dense = calibrate_mag(as_samples(pts), MagFitModel::kCircle);
  EXPECT_EQ(dense.status, MagCalStatus::kShortArc) << dense.message;
  EXPECT_GT(dense.quality.condition_number, 1e3);
}

TEST(MagCalibrationCircle, ArcGateSitsAtHalfATurn) {
  const auto wide = arc_points({12.0, -7.0}, kHorizontal, 200.0 * kDegToRad, 2000, 0.3, 5);
  const MagCalibration ok = calibrate_mag(as_samples(wide), MagFitModel::kCircle);
  ASSERT_TRUE(ok.ok()) << ok.message;
  // The noise (0.3 µT at 9.4 µT: 1.8° of angle) widens the covered arc by a few degrees.
  EXPECT_NEAR(ok.quality.arc_rad, 200.0 * kDegToRad, 10.0 * kDegToRad);
  EXPECT_LT(centre_error(ok), 0.1);
  const auto narrow = arc_points({12.0, -7.0}, kHorizontal, 150.0 * kDegToRad, 2000, 0.3, 6);
  EXPECT_EQ(calibrate_mag(as_samples(narrow), MagFitModel::kCircle).status,
            MagCalStatus::kShortArc);
  MagCalOptions relaxed;
  relaxed.gates.min_arc_circle_rad = 120.0 * kDegToRad;
  EXPECT_TRUE(calibrate_mag(as_samples(narrow), MagFitModel::kCircle, relaxed).ok());
}

TEST(MagCalibrationCircle, GeometricFitIsTheLeastSquaresCircle) {
  // On a quarter arc Taubin and the geometric fit differ; the geometric one has the smaller
  // Σ d² and a zero gradient.
  const auto pts = arc_points({3.0, 4.0}, 9.4, 0.5 * kPi, 3000, 0.3, 7);
  const CircleFit taubin = fit_circle_taubin(pts);
  const CircleFit geometric = fit_circle_geometric(pts);
  ASSERT_EQ(geometric.status, CircleFitStatus::kOk);
  EXPECT_EQ(geometric.method, CircleFitMethod::kGeometric);
  EXPECT_EQ(taubin.method, CircleFitMethod::kTaubin);
  EXPECT_TRUE(geometric.converged);
  EXPECT_GT(geometric.iterations, 0);
  EXPECT_LE(geometric.rms_residual, taubin.rms_residual);
  Eigen::Vector3d gradient = Eigen::Vector3d::Zero();
  for (const auto& p : pts) {
    const Eigen::Vector2d q = p - geometric.centre;
    const double r = q.norm();
    gradient += (r - geometric.radius) * Eigen::Vector3d(-q.x() / r, -q.y() / r, -1.0);
  }
  EXPECT_LT(gradient.norm(), 1e-9 * static_cast<double>(pts.size()));
  // Exact data: the geometric fit stays exact.
  const auto exact = arc_points({-3e4, 5e4}, 20.0, 1.0, 200, 0.0, 1);
  const CircleFit e = fit_circle_geometric(exact);
  ASSERT_EQ(e.status, CircleFitStatus::kOk);
  EXPECT_LT((e.centre - Eigen::Vector2d(-3e4, 5e4)).norm(), 1e-6);
  EXPECT_NEAR(e.radius, 20.0, 1e-6);
}

TEST(MagCalibrationCircle, GeometricFitKeepsTheTaubinRefusals) {
  const double nan = std::numeric_limits<double>::quiet_NaN();
  EXPECT_EQ(fit_circle_geometric({}).status, CircleFitStatus::kTooFewPoints);
  EXPECT_EQ(fit_circle_geometric(std::vector<Eigen::Vector2d>{{1, 2}, {nan, 1}, {3, 3}}).status,
            CircleFitStatus::kNonFinite);
  EXPECT_EQ(fit_circle_geometric(std::vector<Eigen::Vector2d>{{1, 1}, {2, 2}, {3, 3}}).status,
            CircleFitStatus::kCollinear);
  EXPECT_EQ(to_string(CircleFitStatus::kCollinear), "the points are collinear or all equal");
}

TEST(MagCalibrationCircle, BadInputIsRefusedWithItsReason) {
  const auto good = as_samples(arc_points({12.0, -7.0}, kHorizontal, 2.0 * kPi, 400, 0.3, 8));
  // Empty and too few.
  const MagCalibration empty = calibrate_mag({}, MagFitModel::kCircle);
  EXPECT_EQ(empty.status, MagCalStatus::kTooFewPoints);
  EXPECT_NE(empty.message.find("0 magnetometer samples"), std::string::npos) << empty.message;
  const std::vector<Vec3> few(good.begin(), good.begin() + 10);
  const MagCalibration short_record = calibrate_mag(few, MagFitModel::kCircle);
  EXPECT_EQ(short_record.status, MagCalStatus::kTooFewPoints);
  EXPECT_NE(short_record.message.find("at least 20"), std::string::npos);
  // NaN and infinity.
  std::vector<Vec3> with_nan = good;
  with_nan[17].x() = std::numeric_limits<double>::quiet_NaN();
  const MagCalibration nan_cal = calibrate_mag(with_nan, MagFitModel::kCircle);
  EXPECT_EQ(nan_cal.status, MagCalStatus::kNonFinite);
  EXPECT_NE(nan_cal.message.find("sample 17"), std::string::npos) << nan_cal.message;
  std::vector<Vec3> with_inf = good;
  with_inf[3].y() = std::numeric_limits<double>::infinity();
  EXPECT_EQ(calibrate_mag(with_inf, MagFitModel::kCircle).status, MagCalStatus::kNonFinite);
  // A constant channel (stuck x) and all-constant data.
  std::vector<Vec3> stuck = good;
  for (Vec3& s : stuck) s.x() = 4.25;
  const MagCalibration stuck_cal = calibrate_mag(stuck, MagFitModel::kCircle);
  EXPECT_EQ(stuck_cal.status, MagCalStatus::kConstantData);
  EXPECT_NE(stuck_cal.message.find("x = 4.25"), std::string::npos) << stuck_cal.message;
  const std::vector<Vec3> constant(100, Vec3(1.0, 2.0, 3.0));
  EXPECT_EQ(calibrate_mag(constant, MagFitModel::kCircle).status, MagCalStatus::kConstantData);
  // Collinear points (a sensor whose y follows x).
  std::vector<Vec3> line;
  for (int i = 0; i < 100; ++i) line.emplace_back(0.1 * i, 2.0 - 0.3 * 0.1 * i, 0.0);
  EXPECT_EQ(calibrate_mag(line, MagFitModel::kCircle).status, MagCalStatus::kDegenerate);
  // Noise, not a circle.
  sim::NormalGenerator rng(9);
  std::vector<Vec3> blob;
  for (int i = 0; i < 500; ++i) blob.emplace_back(rng.standard_normal(), rng.standard_normal(), 0);
  const MagCalibration blob_cal = calibrate_mag(blob, MagFitModel::kCircle);
  EXPECT_FALSE(blob_cal.ok());
  EXPECT_FALSE(blob_cal.message.empty());
  // No bad input throws; refusals leave the calibration at identity.
  EXPECT_EQ(nan_cal.hard_iron_uT, Vec3::Zero());
}

TEST(MagCalibrationCircle, RadiusAgainstTheExpectedHorizontalField) {
  const auto pts = as_samples(arc_points({12.0, -7.0}, kHorizontal, 2.0 * kPi, 800, 0.3, 10));
  MagCalOptions options;
  options.expected_radius_uT = 9.5;
  const MagCalibration near = calibrate_mag(pts, MagFitModel::kCircle, options);
  ASSERT_TRUE(near.ok()) << near.message;
  EXPECT_NEAR(near.quality.radius_mismatch, kHorizontal / 9.5 - 1.0, 0.01);
  options.expected_radius_uT = 20.0;  // e.g. a mid-latitude field taken for the horizontal one
  const MagCalibration far = calibrate_mag(pts, MagFitModel::kCircle, options);
  EXPECT_EQ(far.status, MagCalStatus::kRadiusMismatch);
  EXPECT_NE(far.message.find("expected 20 µT"), std::string::npos) << far.message;
  // The estimate is still reported with the refusal, for diagnosis.
  EXPECT_NEAR(far.radius_uT, kHorizontal, 0.1);
}

TEST(MagCalibrationCircle, AllFailedGatesAreListed) {
  // A short, sparse arc fails the arc gate and the standard-error gate; both are named.
  const auto pts = as_samples(arc_points({12.0, -7.0}, kHorizontal, 30.0 * kDegToRad, 30, 0.3, 11));
  const MagCalibration cal = calibrate_mag(pts, MagFitModel::kCircle);
  EXPECT_EQ(cal.status, MagCalStatus::kShortArc);
  EXPECT_NE(cal.message.find("max_centre_sigma_ratio"), std::string::npos) << cal.message;
}

TEST(MagCalibrationCircle, StatusNames) {
  EXPECT_EQ(to_string(MagCalStatus::kShortArc), "short_arc");
  EXPECT_EQ(to_string(MagCalStatus::kPlanar), "planar");
  EXPECT_EQ(to_string(MagFitModel::kEllipsoid), "ellipsoid");
  EXPECT_EQ(parse_mag_fit_model("ellipse"), MagFitModel::kEllipse);
  EXPECT_FALSE(parse_mag_fit_model("sphere").has_value());
}

}  // namespace
}  // namespace imurig::est
