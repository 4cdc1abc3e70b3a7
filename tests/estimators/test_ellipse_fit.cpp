// 2-D soft iron: the ellipse fit recovers a known soft-iron matrix (up to what the data
// determine: W Wᵀ, normalised to det W = 1) and the hard iron, on synthetic and simulated data.
#include "estimators/ellipse_fit.hpp"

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

// Points W·R·[cos a, sin a] + b for a over `arc_rad`, with white noise.
std::vector<Eigen::Vector2d> ellipse_points(const Eigen::Matrix2d& w, const Eigen::Vector2d& b,
                                            double radius, double arc_rad, std::size_t n,
                                            double sigma, std::uint64_t seed) {
  sim::NormalGenerator rng(seed);
  std::vector<Eigen::Vector2d> pts;
  for (std::size_t i = 0; i < n; ++i) {
    const double a = arc_rad * static_cast<double>(i) / static_cast<double>(n);
    const Eigen::Vector2d h(radius * std::cos(a), radius * std::sin(a));
    pts.push_back(w * h + b +
                  sigma * Eigen::Vector2d(rng.standard_normal(), rng.standard_normal()));
  }
  return pts;
}

// The symmetric, det-1 representative of W (what the fit reports): (W Wᵀ)^½ / √det.
Eigen::Matrix2d normalised(const Eigen::Matrix2d& w) {
  const Eigen::SelfAdjointEigenSolver<Eigen::Matrix2d> eig(w * w.transpose());
  const Eigen::Matrix2d s = eig.eigenvectors() * eig.eigenvalues().cwiseSqrt().asDiagonal() *
                            eig.eigenvectors().transpose();
  return s / std::sqrt(s.determinant());
}

TEST(EllipseFit, ExactEllipseToRounding) {
  Eigen::Matrix2d w;
  w << 1.3, 0.2, 0.2, 0.8;
  const Eigen::Vector2d b(12.0, -7.0);
  const auto pts = ellipse_points(w, b, 9.4, 2.0 * kPi, 300, 0.0, 1);
  const EllipseFit fit = fit_ellipse(pts);
  ASSERT_EQ(fit.status, EllipseFitStatus::kOk);
  EXPECT_TRUE(fit.direct_start);
  EXPECT_TRUE(fit.converged);
  EXPECT_LT((fit.centre - b).norm(), 1e-9);
  EXPECT_LT((fit.soft_iron - normalised(w)).norm(), 1e-9);
  EXPECT_NEAR(fit.soft_iron.determinant(), 1.0, 1e-12);
  EXPECT_NEAR(fit.radius, 9.4 * std::sqrt(w.determinant()), 1e-9);
  EXPECT_LT(fit.rms_residual, 1e-9);
  for (const auto& p : pts) EXPECT_NEAR(fit.calibrate(p).norm(), fit.radius, 1e-8);
}

TEST(EllipseFit, RecoversAStrongSoftIronFromNoisyPoints) {
  Eigen::Matrix2d w;
  w << 1.2, 0.1, 0.1, 0.85;
  const Eigen::Vector2d b(-4.0, 30.0);
  const auto pts = ellipse_points(w, b, 20.0, 2.0 * kPi, 4000, 0.3, 2);
  const EllipseFit fit = fit_ellipse(pts);
  ASSERT_EQ(fit.status, EllipseFitStatus::kOk);
  const Eigen::Matrix2d truth = normalised(w);
  EXPECT_LT((fit.centre - b).norm(), 0.05);
  EXPECT_LT((fit.soft_iron - truth).cwiseAbs().maxCoeff(), 0.005);
  // Reported standard errors are consistent with the errors.
  EXPECT_LT((fit.centre - b).cwiseAbs().maxCoeff(), 4.0 * fit.centre_sigma.maxCoeff());
  EXPECT_LT((fit.soft_iron - truth).cwiseAbs().maxCoeff(), 4.0 * fit.soft_iron_sigma.maxCoeff());
  // The residual is radial in the calibrated frame: the noise seen through W⁻¹, whose radial
  // variance averaged over the turn is σ²·(1/λ1² + 1/λ2²)/2 (λ the eigenvalues of W, det 1).
  const Eigen::SelfAdjointEigenSolver<Eigen::Matrix2d> eig(truth);
  const double inv2 = eig.eigenvalues().cwiseInverse().squaredNorm() / 2.0;
  EXPECT_NEAR(fit.rms_residual, 0.3 * std::sqrt(inv2), 0.01);
  // A non-symmetric W with the same W Wᵀ gives the same fit (a rotation of h is invisible).
  const double a = 0.4;
  Eigen::Matrix2d rot;
  rot << std::cos(a), -std::sin(a), std::sin(a), std::cos(a);
  const EllipseFit rotated = fit_ellipse(ellipse_points(w * rot, b, 20.0, 2.0 * kPi, 4000, 0.3, 2));
  ASSERT_EQ(rotated.status, EllipseFitStatus::kOk);
  EXPECT_LT((rotated.soft_iron - truth).cwiseAbs().maxCoeff(), 0.005);
}

TEST(EllipseFit, RecoversTheSimulatedSoftIronOfATurntableRotation) {
  // The `realistic` soft iron on the paper's noise, 65 turns at 90 °/s. On the table the sensor
  // sees B_z = −18.5 µT (chip up), so the x-y centre is b_xy + W_xy,z·(−18.5): the soft iron's z
  // column shifts the circle, which is the offset to remove as long as the sensor stays mounted
  // this way.
  Mat3 w;
  w << 1.03, 0.015, -0.01, 0.015, 0.97, 0.02, -0.01, 0.02, 1.01;
  const sim::SimConfig cfg = test::paper_config_with_iron(test::kHardIron, w, 0);
  const std::vector<Vec3> mag = test::rotation_samples(cfg, 90.0, 65.0, 31);
  MagCalOptions options;
  options.expected_radius_uT = std::hypot(5.0, 8.0);
  const MagCalibration cal = calibrate_mag(mag, MagFitModel::kEllipse, options);
  ASSERT_TRUE(cal.ok()) << cal.message;
  const Eigen::Vector2d centre = test::kHardIron.head<2>() + w.block<2, 1>(0, 2) * -18.5;
  EXPECT_LT((cal.hard_iron_uT.head<2>() - centre).norm(), 0.03);
  const Eigen::Matrix2d truth = normalised(w.topLeftCorner<2, 2>());
  EXPECT_LT((cal.soft_iron.topLeftCorner<2, 2>() - truth).cwiseAbs().maxCoeff(), 0.003)
      << cal.soft_iron;
  EXPECT_EQ(cal.soft_iron(2, 2), 1.0);
  EXPECT_EQ(cal.soft_iron(0, 2), 0.0);
  EXPECT_NEAR(cal.radius_uT,
              std::hypot(5.0, 8.0) * std::sqrt(w.topLeftCorner<2, 2>().determinant()), 0.02);
  EXPECT_LT(cal.quality.soft_iron_sigma, 0.002);
  // The calibrated samples lie on a circle: their residual is the noise, where the circle fit
  // of the same samples also sees the ellipticity (±3 % of 9.4 µT).
  const MagCalibration circle = calibrate_mag(mag, MagFitModel::kCircle, options);
  ASSERT_TRUE(circle.ok()) << circle.message;
  EXPECT_LT(cal.quality.rms_residual_uT, 0.32);
  EXPECT_GT(circle.quality.rms_residual_uT, 0.35);
  ::testing::Test::RecordProperty(
      "soft_iron_error",
      std::to_string((cal.soft_iron.topLeftCorner<2, 2>() - truth).cwiseAbs().maxCoeff()));
}

TEST(EllipseFit, CircleDataGiveIdentitySoftIron) {
  const auto pts =
      ellipse_points(Eigen::Matrix2d::Identity(), {1.0, 2.0}, 9.4, 2.0 * kPi, 2000, 0.3, 3);
  const EllipseFit fit = fit_ellipse(pts);
  ASSERT_EQ(fit.status, EllipseFitStatus::kOk);
  EXPECT_LT((fit.soft_iron - Eigen::Matrix2d::Identity()).cwiseAbs().maxCoeff(),
            4.0 * fit.soft_iron_sigma.maxCoeff() + 1e-3);
}

TEST(EllipseFit, ShortArcIsRefusedByTheGate) {
  Eigen::Matrix2d w;
  w << 1.1, 0.0, 0.0, 0.9;
  std::vector<Vec3> samples;
  for (const auto& p : ellipse_points(w, {3.0, 3.0}, 9.4, 0.6 * kPi, 3000, 0.3, 4)) {
    samples.emplace_back(p.x(), p.y(), -18.0);
  }
  const MagCalibration cal = calibrate_mag(samples, MagFitModel::kEllipse);
  EXPECT_EQ(cal.status, MagCalStatus::kShortArc) << cal.message;
  EXPECT_NE(cal.message.find("min_arc_ellipse_rad"), std::string::npos);
}

TEST(EllipseFit, DegenerateInputsGiveTheirStatus) {
  const double nan = std::numeric_limits<double>::quiet_NaN();
  using V = std::vector<Eigen::Vector2d>;
  EXPECT_EQ(fit_ellipse(V{}).status, EllipseFitStatus::kTooFewPoints);
  EXPECT_EQ(fit_ellipse(V{{1, 0}, {0, 1}, {-1, 0}, {0, -1}, {0.7, 0.7}}).status,
            EllipseFitStatus::kTooFewPoints);
  EXPECT_EQ(fit_ellipse(V{{1, 0}, {0, 1}, {-1, 0}, {0, -1}, {0.7, 0.7}, {nan, 0}}).status,
            EllipseFitStatus::kNonFinite);
  EXPECT_EQ(fit_ellipse(V(10, Eigen::Vector2d(2, 3))).status, EllipseFitStatus::kConstant);
  V line;
  for (int i = 0; i < 50; ++i) line.emplace_back(i, 2.0 * i + 1.0);
  EXPECT_EQ(fit_ellipse(line).status, EllipseFitStatus::kCollinear);
  // A hyperbola is not an ellipse; whatever the fit finds must not be reported as one that
  // passes the gates.
  V hyperbola;
  for (int i = -40; i <= 40; ++i) {
    const double t = 0.05 * i;
    hyperbola.emplace_back(std::cosh(t), std::sinh(t));
  }
  const EllipseFit h = fit_ellipse(hyperbola);
  if (h.status == EllipseFitStatus::kOk) {
    std::vector<Vec3> s;
    for (const auto& p : hyperbola) s.emplace_back(p.x(), p.y(), 0.0);
    EXPECT_FALSE(calibrate_mag(s, MagFitModel::kEllipse).ok());
  }
  EXPECT_EQ(to_string(EllipseFitStatus::kCollinear), "the points are collinear");
}

}  // namespace
}  // namespace imurig::est
