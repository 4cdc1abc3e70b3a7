// 3-D hard + soft iron: the ellipsoid fit on data that cover the sphere, and its refusal of the
// planar data of a one-axis turntable rotation (and of a flipped pair, two parallel circles,
// through which a whole family of ellipsoids passes).
#include "estimators/ellipsoid_fit.hpp"

#include <gtest/gtest.h>

#include <Eigen/Eigenvalues>
#include <cmath>
#include <limits>
#include <vector>

#include "estimators/mag_calibration.hpp"
#include "rig/sim/normal.hpp"
#include "test_mag_calibration_support.hpp"

namespace imurig::est {
namespace {

const double kFieldNorm = Vec3(5.0, 8.0, 18.5).norm();

Mat3 realistic_soft_iron() {
  Mat3 s;
  s << 1.03, 0.015, -0.01, 0.015, 0.97, 0.02, -0.01, 0.02, 1.01;
  return s;
}

// The symmetric det-1 representative of W: (W Wᵀ)^½ / det^(1/3).
Mat3 normalised(const Mat3& w) {
  const Eigen::SelfAdjointEigenSolver<Mat3> eig(w * w.transpose());
  const Mat3 s = eig.eigenvectors() * eig.eigenvalues().cwiseSqrt().asDiagonal() *
                 eig.eigenvectors().transpose();
  return s / std::cbrt(s.determinant());
}

std::vector<Vec3> sphere_points(const Mat3& w, const Vec3& b, double radius, std::size_t n,
                                double sigma, std::uint64_t seed) {
  sim::NormalGenerator rng(seed);
  std::vector<Vec3> pts;
  for (std::size_t i = 0; i < n; ++i) {
    Vec3 u(rng.standard_normal(), rng.standard_normal(), rng.standard_normal());
    u.normalize();
    const Vec3 noise(rng.standard_normal(), rng.standard_normal(), rng.standard_normal());
    pts.push_back(w * (radius * u) + b + sigma * noise);
  }
  return pts;
}

TEST(EllipsoidFit, ExactEllipsoidToRounding) {
  Mat3 w;
  w << 1.2, 0.1, -0.05, 0.1, 0.9, 0.08, -0.05, 0.08, 1.1;
  const Vec3 b(12.0, -7.0, 20.0);
  const auto pts = sphere_points(w, b, 21.5, 500, 0.0, 1);
  const EllipsoidFit fit = fit_ellipsoid(pts);
  ASSERT_EQ(fit.status, EllipsoidFitStatus::kOk);
  EXPECT_TRUE(fit.direct_start);
  EXPECT_TRUE(fit.converged);
  EXPECT_LT((fit.centre - b).norm(), 1e-9);
  EXPECT_LT((fit.soft_iron - normalised(w)).cwiseAbs().maxCoeff(), 1e-9);
  EXPECT_NEAR(fit.soft_iron.determinant(), 1.0, 1e-12);
  EXPECT_NEAR(fit.radius, 21.5 * std::cbrt(w.determinant()), 1e-9);
  EXPECT_LT(fit.rms_residual, 1e-9);
  EXPECT_GT(fit.thickness_ratio, 0.5);
}

TEST(EllipsoidFit, RecoversHardAndSoftIronFromSphereCoveringPoints) {
  const Mat3 w = realistic_soft_iron();
  const auto pts = sphere_points(w, test::kHardIron, kFieldNorm, 3000, 0.3, 2);
  MagCalOptions options;
  options.expected_radius_uT = kFieldNorm;
  const MagCalibration cal = calibrate_mag(pts, MagFitModel::kEllipsoid, options);
  ASSERT_TRUE(cal.ok()) << cal.message;
  EXPECT_TRUE(cal.z_determined);
  EXPECT_LT((cal.hard_iron_uT - test::kHardIron).norm(), 0.05);
  const Mat3 truth = normalised(w);
  EXPECT_LT((cal.soft_iron - truth).cwiseAbs().maxCoeff(), 0.003) << cal.soft_iron;
  EXPECT_LT((cal.hard_iron_uT - test::kHardIron).cwiseAbs().maxCoeff(),
            4.0 * cal.quality.hard_iron_sigma_uT.maxCoeff());
  EXPECT_GT(cal.quality.sphere_coverage, 0.95);
  EXPECT_EQ(cal.quality.cells_total, 72);
  EXPECT_NEAR(cal.radius_uT, kFieldNorm * std::cbrt(w.determinant()), 0.02);
  for (const Vec3& p : pts) EXPECT_NEAR(cal.apply(p).norm(), cal.radius_uT, 1.5);
}

TEST(EllipsoidFit, RecoversTheSimulatedIronFromTurntableRunsInManyMountings) {
  // Realistic rotation data: one turn at 90 °/s in each of 14 mountings (table axis along the
  // sensor's ±x, ±y, ±z and the 8 diagonals), the `realistic` hard and soft iron, paper noise.
  const Mat3 w = realistic_soft_iron();
  std::vector<Vec3> mag;
  std::uint64_t seed = 40;
  std::vector<Vec3> axes = {{1, 0, 0}, {-1, 0, 0}, {0, 1, 0}, {0, -1, 0}, {0, 0, 1}, {0, 0, -1}};
  for (int sx : {-1, 1}) {
    for (int sy : {-1, 1}) {
      for (int sz : {-1, 1}) axes.push_back(Vec3(sx, sy, sz).normalized());
    }
  }
  for (const Vec3& axis_in_sensor : axes) {
    sim::SimConfig cfg = test::paper_config_with_iron(test::kHardIron, w, 0);
    // q_table_sensor maps the sensor axis `axis_in_sensor` onto the table axis z_T.
    cfg.world.q_table_sensor = Quat::FromTwoVectors(axis_in_sensor, Vec3::UnitZ());
    const std::vector<Vec3> run = test::rotation_samples(cfg, 90.0, 1.0, seed++, 0.5);
    mag.insert(mag.end(), run.begin(), run.end());
  }
  MagCalOptions options;
  options.expected_radius_uT = kFieldNorm;
  const MagCalibration cal = calibrate_mag(mag, MagFitModel::kEllipsoid, options);
  ASSERT_TRUE(cal.ok()) << cal.message;
  EXPECT_LT((cal.hard_iron_uT - test::kHardIron).norm(), 0.1);
  EXPECT_LT((cal.soft_iron - normalised(w)).cwiseAbs().maxCoeff(), 0.005) << cal.soft_iron;
  ::testing::Test::RecordProperty("hard_iron_error_uT",
                                  std::to_string((cal.hard_iron_uT - test::kHardIron).norm()));
  ::testing::Test::RecordProperty("sphere_coverage", std::to_string(cal.quality.sphere_coverage));
}

TEST(EllipsoidFit, RefusesThePlanarDataOfOneTurntableRotation) {
  const sim::SimConfig cfg =
      test::paper_config_with_iron(test::kHardIron, realistic_soft_iron(), 0);
  const std::vector<Vec3> mag = test::rotation_samples(cfg, 90.0, 10.0, 51);
  const EllipsoidFit fit = fit_ellipsoid(mag);
  EXPECT_EQ(fit.status, EllipsoidFitStatus::kPlanar);
  EXPECT_LT(fit.thickness_ratio, 0.06);  // the noise over the horizontal field, ~0.045
  const MagCalibration cal = calibrate_mag(mag, MagFitModel::kEllipsoid);
  EXPECT_EQ(cal.status, MagCalStatus::kPlanar);
  EXPECT_NE(cal.message.find("flipped pair"), std::string::npos) << cal.message;
  EXPECT_FALSE(cal.z_determined);
  // Exactly planar points too, at any orientation of the plane.
  std::vector<Vec3> tilted;
  const Mat3 r = Eigen::AngleAxisd(0.7, Vec3(1, 2, 0).normalized()).toRotationMatrix();
  for (int i = 0; i < 200; ++i) {
    const double a = 2.0 * kPi * i / 200.0;
    tilted.push_back(r * Vec3(9.4 * std::cos(a), 9.4 * std::sin(a), 0.0) + test::kHardIron);
  }
  EXPECT_EQ(fit_ellipsoid(tilted).status, EllipsoidFitStatus::kPlanar);
}

TEST(EllipsoidFit, RefusesAFlippedPairOfParallelCircles) {
  // Two parallel circles are not planar, but every member of the pencil sphere + t·(plane 1)·
  // (plane 2) passes through both: the fit is undetermined and must say so.
  sim::SimConfig up = test::paper_config_with_iron(test::kHardIron, Mat3::Identity(), 0);
  sim::SimConfig down = up;
  down.world.q_table_sensor = test::chip_down_mounting();
  const std::vector<Vec3> a = test::rotation_samples(up, 90.0, 10.0, 61);
  const std::vector<Vec3> b = test::rotation_samples(down, 90.0, 10.0, 62);
  const MagCalibration cal = calibrate_mag_turntable(a, b, MagFitModel::kEllipsoid);
  // The noise breaks the degeneracy only statistically (the fit then picks the member whose
  // residual gradient is smallest, a bias the standard errors do not show), so the refusal rests
  // on the geometry: two rings occupy 24 of the 72 cells, below the half-sphere gate.
  EXPECT_EQ(cal.status, MagCalStatus::kPoorCoverage) << cal.message;
  EXPECT_NEAR(cal.quality.sphere_coverage, 24.0 / 72.0, 0.03);
}

TEST(EllipsoidFit, DegenerateInputsGiveTheirStatus) {
  const auto good = sphere_points(Mat3::Identity(), Vec3::Zero(), 20.0, 200, 0.3, 3);
  EXPECT_EQ(fit_ellipsoid({}).status, EllipsoidFitStatus::kTooFewPoints);
  EXPECT_EQ(fit_ellipsoid(std::span(good).first(11)).status, EllipsoidFitStatus::kTooFewPoints);
  std::vector<Vec3> with_nan = good;
  with_nan[5].z() = std::numeric_limits<double>::quiet_NaN();
  EXPECT_EQ(fit_ellipsoid(with_nan).status, EllipsoidFitStatus::kNonFinite);
  EXPECT_EQ(fit_ellipsoid(std::vector<Vec3>(50, Vec3(1, 2, 3))).status,
            EllipsoidFitStatus::kConstant);
  std::vector<Vec3> line;
  for (int i = 0; i < 50; ++i) line.push_back(Vec3(1, 2, 3) * i);
  EXPECT_EQ(fit_ellipsoid(line).status, EllipsoidFitStatus::kPlanar);
  // Through the gates: too few for the ellipsoid's min_points, a constant channel, NaN.
  EXPECT_EQ(calibrate_mag(std::span(good).first(50), MagFitModel::kEllipsoid).status,
            MagCalStatus::kTooFewPoints);
  std::vector<Vec3> stuck_z = good;
  for (Vec3& p : stuck_z) p.z() = 0.0;
  EXPECT_EQ(calibrate_mag(stuck_z, MagFitModel::kEllipsoid).status, MagCalStatus::kConstantData);
  EXPECT_EQ(calibrate_mag(with_nan, MagFitModel::kEllipsoid).status, MagCalStatus::kNonFinite);
  EXPECT_EQ(to_string(EllipsoidFitStatus::kPlanar).substr(0, 21), "the points are planar");
}

TEST(EllipsoidFit, PoorCoverageIsRefused) {
  // A cap of the sphere (directions within 45° of +z: 12 of 72 cells): thick enough, but a small
  // patch.
  sim::NormalGenerator rng(4);
  std::vector<Vec3> cap;
  while (cap.size() < 2000) {
    Vec3 u(rng.standard_normal(), rng.standard_normal(), rng.standard_normal());
    u.normalize();
    if (u.z() < std::cos(45.0 * kDegToRad)) continue;
    cap.push_back(20.0 * u +
                  0.3 * Vec3(rng.standard_normal(), rng.standard_normal(), rng.standard_normal()));
  }
  const MagCalibration cal = calibrate_mag(cap, MagFitModel::kEllipsoid);
  EXPECT_FALSE(cal.ok());
  EXPECT_NE(cal.message.find("min_sphere_coverage"), std::string::npos) << cal.message;
}

}  // namespace
}  // namespace imurig::est
