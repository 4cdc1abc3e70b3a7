#include "estimators/circle_fit.hpp"

#include <gtest/gtest.h>

#include <Eigen/SVD>
#include <algorithm>
#include <cmath>
#include <cstdint>
#include <limits>
#include <string>
#include <utility>
#include <vector>

#include "estimators/types.hpp"
#include "rig/sim/normal.hpp"

namespace imurig::est {
namespace {

std::vector<Eigen::Vector2d> circle_points(const Eigen::Vector2d& centre, double radius,
                                           double arc_rad, std::size_t n, double sigma,
                                           std::uint64_t seed) {
  sim::NormalGenerator rng(seed);
  std::vector<Eigen::Vector2d> pts;
  pts.reserve(n);
  for (std::size_t i = 0; i < n; ++i) {
    const double a = arc_rad * static_cast<double>(i) / static_cast<double>(n);
    pts.emplace_back(centre.x() + radius * std::cos(a) + sigma * rng.standard_normal(),
                     centre.y() + radius * std::sin(a) + sigma * rng.standard_normal());
  }
  return pts;
}

// Independent reference: Taubin's fit by SVD (Chernov's CircleFitByTaubin): the right singular
// vector of the smallest singular value of [(z − z̄)/(2√z̄), x, y] on centred data.
CircleFit taubin_svd(const std::vector<Eigen::Vector2d>& pts) {
  Eigen::Vector2d mean = Eigen::Vector2d::Zero();
  for (const auto& p : pts) mean += p;
  mean /= static_cast<double>(pts.size());
  Eigen::MatrixXd m(pts.size(), 3);
  double z_mean = 0.0;
  for (std::size_t i = 0; i < pts.size(); ++i) z_mean += (pts[i] - mean).squaredNorm();
  z_mean /= static_cast<double>(pts.size());
  for (std::size_t i = 0; i < pts.size(); ++i) {
    const Eigen::Vector2d q = pts[i] - mean;
    m(static_cast<Eigen::Index>(i), 0) = (q.squaredNorm() - z_mean) / (2.0 * std::sqrt(z_mean));
    m(static_cast<Eigen::Index>(i), 1) = q.x();
    m(static_cast<Eigen::Index>(i), 2) = q.y();
  }
  const Eigen::JacobiSVD<Eigen::MatrixXd> svd(m, Eigen::ComputeThinV);
  Eigen::Vector3d v = svd.matrixV().col(2);
  const double a = v(0) / (2.0 * std::sqrt(z_mean));
  const double d = -z_mean * a;
  CircleFit f;
  f.centre = mean - Eigen::Vector2d(v(1), v(2)) / (2.0 * a);
  f.radius = std::sqrt(v(1) * v(1) + v(2) * v(2) - 4.0 * a * d) / (2.0 * std::abs(a));
  return f;
}

TEST(CircleFit, NoisyFullCircleRecoversTheHardIron) {
  // Paper Fig. 4 scale: horizontal field 9.4 µT, 0.3 µT noise, hard iron (12, −7) µT.
  const Eigen::Vector2d centre(12.0, -7.0);
  const auto pts = circle_points(centre, 9.4, 2.0 * kPi, 5000, 0.3, 11);
  const CircleFit fit = fit_circle_taubin(pts);
  ASSERT_EQ(fit.status, CircleFitStatus::kOk);
  EXPECT_EQ(fit.points, 5000u);
  EXPECT_LT((fit.centre - centre).norm(), 0.05);
  EXPECT_NEAR(fit.radius, 9.4, 0.05);
  EXPECT_NEAR(fit.rms_residual, 0.3, 0.02);
  ::testing::Test::RecordProperty("centre_error_uT", std::to_string((fit.centre - centre).norm()));
}

TEST(CircleFit, ExactCircleToRounding) {
  for (const auto& [centre, radius] : std::vector<std::pair<Eigen::Vector2d, double>>{
           {{12.0, -7.0}, 9.4}, {{-3e4, 5e4}, 0.02}, {{1e-6, 2e-6}, 3e-6}}) {
    for (const double arc : {2.0 * kPi, 0.5 * kPi, 0.1}) {
      const auto pts = circle_points(centre, radius, arc, 200, 0.0, 1);
      const CircleFit fit = fit_circle_taubin(pts);
      ASSERT_EQ(fit.status, CircleFitStatus::kOk);
      const double tol = 1e-9 * std::max(1.0, centre.norm() / radius) * radius;
      EXPECT_LT((fit.centre - centre).norm(), tol) << "arc " << arc << " r " << radius;
      EXPECT_NEAR(fit.radius, radius, tol);
      EXPECT_LT(fit.rms_residual, tol);
    }
  }
}

TEST(CircleFit, QuarterArcStillReasonableAndIsTaubinsSolution) {
  const Eigen::Vector2d centre(12.0, -7.0);
  const auto pts = circle_points(centre, 9.4, 0.5 * kPi, 5000, 0.3, 12);
  const CircleFit fit = fit_circle_taubin(pts);
  ASSERT_EQ(fit.status, CircleFitStatus::kOk);
  EXPECT_LT((fit.centre - centre).norm(), 0.3);
  EXPECT_NEAR(fit.radius, 9.4, 0.3);
  EXPECT_NEAR(fit.rms_residual, 0.3, 0.02);
  // The Newton root is the Taubin solution (not Kåsa's fallback): same as the SVD form.
  const CircleFit ref = taubin_svd(pts);
  EXPECT_LT((fit.centre - ref.centre).norm(), 1e-9);
  EXPECT_NEAR(fit.radius, ref.radius, 1e-9);
  ::testing::Test::RecordProperty("centre_error_uT", std::to_string((fit.centre - centre).norm()));
  ::testing::Test::RecordProperty("radius_error_uT", std::to_string(fit.radius - 9.4));
}

TEST(CircleFit, ShortNoisyArcMatchesSvdTaubin) {
  const auto pts = circle_points({3.0, 4.0}, 9.4, 0.6, 400, 0.3, 13);
  const CircleFit fit = fit_circle_taubin(pts);
  ASSERT_EQ(fit.status, CircleFitStatus::kOk);
  const CircleFit ref = taubin_svd(pts);
  EXPECT_LT((fit.centre - ref.centre).norm(), 1e-8 * ref.radius);
  EXPECT_NEAR(fit.radius, ref.radius, 1e-8 * ref.radius);
}

void expect_status(const std::vector<Eigen::Vector2d>& pts, CircleFitStatus status) {
  const CircleFit fit = fit_circle_taubin(pts);
  EXPECT_EQ(fit.status, status);
  EXPECT_EQ(fit.points, pts.size());
  EXPECT_TRUE(fit.centre.allFinite());
  EXPECT_TRUE(std::isfinite(fit.radius));
  EXPECT_TRUE(std::isfinite(fit.rms_residual));
}

TEST(CircleFit, DegenerateInputsGiveTheirStatus) {
  expect_status({}, CircleFitStatus::kTooFewPoints);
  expect_status({{1.0, 2.0}}, CircleFitStatus::kTooFewPoints);
  expect_status({{1.0, 2.0}, {3.0, 4.0}}, CircleFitStatus::kTooFewPoints);
  expect_status({{1.0, 2.0}, {3.0, 4.0}, {5.0, 6.0}}, CircleFitStatus::kCollinear);
  std::vector<Eigen::Vector2d> line;
  for (int i = 0; i < 100; ++i) line.emplace_back(0.1 * i - 3.0, -0.37 * (0.1 * i - 3.0) + 2.0);
  expect_status(line, CircleFitStatus::kCollinear);
  expect_status({{1.0, 1.0}, {1.0, 1.0}, {1.0, 1.0}}, CircleFitStatus::kCollinear);
  const double nan = std::numeric_limits<double>::quiet_NaN();
  const double inf = std::numeric_limits<double>::infinity();
  expect_status({{1.0, 2.0}, {nan, 4.0}, {5.0, 0.0}}, CircleFitStatus::kNonFinite);
  expect_status({{1.0, 2.0}, {3.0, 4.0}, {5.0, inf}}, CircleFitStatus::kNonFinite);
  // Three points that are not collinear define a circle exactly.
  const CircleFit three = fit_circle_taubin(std::vector<Eigen::Vector2d>{{1, 0}, {0, 1}, {-1, 0}});
  ASSERT_EQ(three.status, CircleFitStatus::kOk);
  EXPECT_LT(three.centre.norm(), 1e-14);
  EXPECT_NEAR(three.radius, 1.0, 1e-14);
}

TEST(CircleFit, ResidualHelper) {
  const std::vector<Eigen::Vector2d> pts{{2.0, 0.0}, {0.0, 3.0}};
  EXPECT_NEAR(circle_rms_residual(pts, Eigen::Vector2d::Zero(), 2.0), std::sqrt(0.5), 1e-15);
  EXPECT_EQ(circle_rms_residual({}, Eigen::Vector2d::Zero(), 1.0), 0.0);
}

}  // namespace
}  // namespace imurig::est
