#include "estimators/qmethod.hpp"

#include <gtest/gtest.h>

#include <Eigen/Eigenvalues>
#include <Eigen/SVD>
#include <array>
#include <cmath>
#include <cstdint>
#include <limits>
#include <vector>

#include "estimators/quaternion.hpp"
#include "rig/sim/normal.hpp"

namespace imurig::est {
namespace {

Vec3 random_unit(sim::NormalGenerator& rng) {
  Vec3 v(rng.standard_normal(), rng.standard_normal(), rng.standard_normal());
  return v.normalized();
}

Quat random_attitude(sim::NormalGenerator& rng) {
  Quat q(rng.standard_normal(), rng.standard_normal(), rng.standard_normal(),
         rng.standard_normal());
  return q.normalized();
}

// Markley's SVD method (Markley 1988): B = Σ a_i b_i r_iᵀ = U S Vᵀ,
// R_bw = U diag(1, 1, det U det V) Vᵀ; returned as q_wb.
Quat svd_wahba(const std::vector<VectorObservation>& obs) {
  Mat3 b = Mat3::Zero();
  for (const VectorObservation& o : obs) {
    b += o.weight * o.body.normalized() * o.reference.normalized().transpose();
  }
  const Eigen::JacobiSVD<Mat3> svd(b, Eigen::ComputeFullU | Eigen::ComputeFullV);
  const Mat3 u = svd.matrixU();
  const Mat3 v = svd.matrixV();
  const Eigen::Vector3d d(1.0, 1.0, u.determinant() * v.determinant());
  const Mat3 r_bw = u * d.asDiagonal() * v.transpose();
  return Quat(Mat3(r_bw.transpose())).normalized();
}

// Wahba's cost ½ Σ a_i ‖b_i − R_bw r_i‖² with normalised vectors (paper eq. (3)).
double wahba_cost(const std::vector<VectorObservation>& obs, const Quat& q_wb) {
  const Mat3 r_bw = q_wb.toRotationMatrix().transpose();
  double cost = 0.0;
  for (const VectorObservation& o : obs) {
    cost += 0.5 * o.weight * (o.body.normalized() - r_bw * o.reference.normalized()).squaredNorm();
  }
  return cost;
}

void expect_valid_failure(const QMethodResult& r, QMethodStatus expected) {
  EXPECT_EQ(r.status, expected);
  EXPECT_TRUE(is_unit(r.q_wb, 1e-15));
  EXPECT_TRUE(std::isfinite(r.loss));
}

TEST(QMethod, NoiseFreeReturnsBodyToWorld) {
  const Quat q_wb = from_euler_zyx(0.7, -0.3, 2.8);
  const Vec3 r_acc(0.0, 0.0, -1.0);
  const Vec3 r_mag = Vec3(5.0, 8.0, 18.5).normalized();
  // b = R_bw r, with arbitrary scales: only directions matter.
  const std::vector<VectorObservation> obs{{9.81 * (q_wb.conjugate() * r_acc), r_acc, 2.0},
                                           {21.0 * (q_wb.conjugate() * r_mag), 3.0 * r_mag, 0.5}};
  const QMethodResult d = davenport_q_method(obs);
  ASSERT_EQ(d.status, QMethodStatus::kOk);
  EXPECT_LT(attitude_angle(d.q_wb, q_wb), 1e-12);
  EXPECT_NEAR(d.loss, 0.0, 1e-14);
  const QMethodResult t = two_vector_attitude(obs[0], obs[1]);
  ASSERT_EQ(t.status, QMethodStatus::kOk);
  EXPECT_LT(attitude_angle(t.q_wb, q_wb), 1e-12);
  EXPECT_NEAR(t.loss, 0.0, 1e-14);
  EXPECT_GE(d.q_wb.w(), 0.0);
  EXPECT_GE(t.q_wb.w(), 0.0);
}

TEST(QMethod, MatchesSvdSolutionOfWahba) {
  sim::NormalGenerator rng(20240601);
  double worst_angle = 0.0;
  double worst_loss = 0.0;
  for (int trial = 0; trial < 2000; ++trial) {
    const Quat q_true = random_attitude(rng);
    const int n = 2 + trial % 5;  // 2..6 vectors
    const double sigma = 0.001 + 0.05 * rng.uniform();
    std::vector<VectorObservation> obs;
    for (int i = 0; i < n; ++i) {
      const Vec3 r = random_unit(rng);
      Vec3 b = q_true.conjugate() * r;
      b += sigma * Vec3(rng.standard_normal(), rng.standard_normal(), rng.standard_normal());
      obs.push_back(
          {(0.5 + rng.uniform()) * b, (0.5 + rng.uniform()) * r, 0.1 + 10.0 * rng.uniform()});
    }
    const QMethodResult d = davenport_q_method(obs);
    ASSERT_EQ(d.status, QMethodStatus::kOk) << "trial " << trial;
    const Quat q_svd = svd_wahba(obs);
    worst_angle = std::max(worst_angle, attitude_angle(d.q_wb, q_svd));
    // The loss is the minimum of the cost: it equals the cost at the solution.
    worst_loss = std::max(worst_loss, std::abs(d.loss - wahba_cost(obs, q_svd)));
    EXPECT_TRUE(is_unit(d.q_wb, 1e-14));
  }
  EXPECT_LT(worst_angle, 1e-9);
  EXPECT_LT(worst_loss, 1e-10);
}

// Davenport's solution in long double, from the same double inputs: the reference that separates
// the closed form's rounding from the double eigen solver's (whose eigenvector error grows like
// ε/gap, and the gap of K shrinks to 2·min(a_i)/Σa_i for unbalanced weights).
Quat davenport_long_double(const VectorObservation& a, const VectorObservation& b) {
  using M3 = Eigen::Matrix<long double, 3, 3>;
  using V3 = Eigen::Matrix<long double, 3, 1>;
  using M4 = Eigen::Matrix<long double, 4, 4>;
  M3 bm = M3::Zero();
  for (const VectorObservation* o : {&a, &b}) {
    V3 bb = o->body.cast<long double>();
    V3 rr = o->reference.cast<long double>();
    bm += static_cast<long double>(o->weight) * (bb / bb.norm()) * (rr / rr.norm()).transpose();
  }
  const long double sg = bm.trace();
  const V3 z(bm(1, 2) - bm(2, 1), bm(2, 0) - bm(0, 2), bm(0, 1) - bm(1, 0));
  M4 k;
  k(0, 0) = sg;
  k.block<3, 1>(1, 0) = z;
  k.block<1, 3>(0, 1) = z.transpose();
  k.block<3, 3>(1, 1) = bm + bm.transpose() - sg * M3::Identity();
  const Eigen::SelfAdjointEigenSolver<M4> eig(k);
  const Eigen::Vector4d e = eig.eigenvectors().col(3).cast<double>();
  return Quat(e(0), e(1), e(2), e(3)).normalized();
}

struct TwoVectorCase {
  VectorObservation a;
  VectorObservation b;
};

// Random well-posed two-vector cases with mixed noise up to large misfits (so that δ and φ cover a
// wide range) and weights a_i = 10^(u · max_decades).
std::vector<TwoVectorCase> two_vector_cases(std::uint64_t seed, double max_decades, int count) {
  sim::NormalGenerator rng(seed);
  std::vector<TwoVectorCase> cases;
  while (static_cast<int>(cases.size()) < count) {
    const Quat q_true = random_attitude(rng);
    const Vec3 r1 = random_unit(rng);
    const Vec3 r2 = random_unit(rng);
    if (r1.cross(r2).norm() < 0.05) continue;  // degenerate geometry is tested below
    const double sigma = 0.3 * rng.uniform();
    Vec3 b1 = q_true.conjugate() * r1;
    Vec3 b2 = q_true.conjugate() * r2;
    b1 += sigma * Vec3(rng.standard_normal(), rng.standard_normal(), rng.standard_normal());
    b2 += sigma * Vec3(rng.standard_normal(), rng.standard_normal(), rng.standard_normal());
    if (b1.normalized().cross(b2.normalized()).norm() < 0.05) continue;
    cases.push_back({{b1, r1, std::pow(10.0, max_decades * rng.uniform())},
                     {b2, r2, std::pow(10.0, max_decades * rng.uniform())}});
  }
  return cases;
}

TEST(QMethod, TwoVectorClosedFormMatchesDavenport) {
  // Weight ratios up to 100 (the filters use ≈ 4: σ_acc/g = 0.007 against σ_mag/|B0| = 0.014).
  double worst_q = 0.0;
  double worst_loss = 0.0;
  for (const TwoVectorCase& c : two_vector_cases(77, 2.0, 5000)) {
    const std::array<VectorObservation, 2> pair{c.a, c.b};
    const QMethodResult d = davenport_q_method(pair);
    const QMethodResult t = two_vector_attitude(c.a, c.b);
    ASSERT_EQ(d.status, QMethodStatus::kOk);
    ASSERT_EQ(t.status, QMethodStatus::kOk);
    const Quat t_aligned = same_hemisphere(t.q_wb, d.q_wb);
    worst_q = std::max(worst_q, (t_aligned.coeffs() - d.q_wb.coeffs()).norm());
    worst_loss = std::max(worst_loss, std::abs(t.loss - d.loss) / (c.a.weight + c.b.weight));
  }
  EXPECT_LT(worst_q, 1e-12);
  EXPECT_LT(worst_loss, 1e-12);
}

TEST(QMethod, TwoVectorClosedFormMatchesLongDoubleDavenportForUnbalancedWeights) {
  // Weight ratios up to 10⁴: here the double eigen solver itself drifts to ~3e-11, the closed
  // form stays at rounding level against the long-double solution.
  double worst_q = 0.0;
  for (const TwoVectorCase& c : two_vector_cases(78, 4.0, 2000)) {
    const QMethodResult t = two_vector_attitude(c.a, c.b);
    ASSERT_EQ(t.status, QMethodStatus::kOk);
    const Quat ref = davenport_long_double(c.a, c.b);
    worst_q = std::max(worst_q, (same_hemisphere(t.q_wb, ref).coeffs() - ref.coeffs()).norm());
  }
  EXPECT_LT(worst_q, 1e-13);
}

TEST(QMethod, DegenerateInputsGiveTheirStatus) {
  const double nan = std::numeric_limits<double>::quiet_NaN();
  const double inf = std::numeric_limits<double>::infinity();
  const VectorObservation good_a{Vec3(0.1, 0.2, -1.0), Vec3(0.0, 0.0, -1.0), 2.0};
  const VectorObservation good_b{Vec3(0.5, 0.3, 0.8), Vec3(0.2, 0.4, 0.9), 1.0};

  auto both = [&](const VectorObservation& a, const VectorObservation& b, QMethodStatus expected) {
    const std::array<VectorObservation, 2> pair{a, b};
    expect_valid_failure(davenport_q_method(pair), expected);
    expect_valid_failure(two_vector_attitude(a, b), expected);
  };

  expect_valid_failure(davenport_q_method({}), QMethodStatus::kTooFewVectors);
  expect_valid_failure(davenport_q_method(std::span(&good_a, 1)), QMethodStatus::kTooFewVectors);

  VectorObservation x = good_b;
  x.body.y() = nan;
  both(good_a, x, QMethodStatus::kNonFinite);
  x = good_b;
  x.reference.z() = inf;
  both(x, good_a, QMethodStatus::kNonFinite);
  x = good_b;
  x.weight = nan;
  both(good_a, x, QMethodStatus::kNonFinite);

  x = good_b;
  x.weight = -1e-3;
  both(good_a, x, QMethodStatus::kNegativeWeight);

  x = good_b;
  x.body = Vec3::Zero();
  both(good_a, x, QMethodStatus::kZeroVector);
  x = good_b;
  x.body = 1e-13 * good_a.body;  // zero relative to the other body vector
  both(good_a, x, QMethodStatus::kZeroVector);
  x = good_b;
  x.reference = Vec3::Zero();
  both(x, good_a, QMethodStatus::kZeroVector);

  x = good_b;
  x.weight = 0.0;
  both(good_a, x, QMethodStatus::kTooFewVectors);

  // Parallel and antiparallel directions, in the body or in the reference frame.
  x = good_b;
  x.body = 3.0 * good_a.body;
  both(good_a, x, QMethodStatus::kParallelVectors);
  x = good_b;
  x.body = -good_a.body + Vec3(1e-8, 0.0, 0.0);
  both(good_a, x, QMethodStatus::kParallelVectors);
  x = good_b;
  x.reference = -2.0 * good_a.reference;
  both(good_a, x, QMethodStatus::kParallelVectors);
  // Slightly above the threshold is still solved.
  x = good_b;
  x.body = good_a.body.normalized() + Vec3(1e-4, 0.0, 0.0);
  both(good_a, good_a, QMethodStatus::kParallelVectors);
  EXPECT_EQ(two_vector_attitude(good_a, x).status, QMethodStatus::kOk);

  // More than two vectors, all parallel in the reference frame: rotation about it is free.
  const std::vector<VectorObservation> three{
      good_a, {good_b.body, -good_a.reference, 1.0}, {Vec3(1, 0, 0), good_a.reference, 1.0}};
  expect_valid_failure(davenport_q_method(three), QMethodStatus::kParallelVectors);
}

TEST(QMethod, ExtremeScalesAreNormalisedSafely) {
  const Quat q_wb = from_euler_zyx(-1.0, 0.4, 0.2);
  const Vec3 r1(0.0, 0.0, -1.0);
  const Vec3 r2(0.3, 0.9, 0.1);
  const VectorObservation a{1e-200 * (q_wb.conjugate() * r1), r1, 1.0};
  const VectorObservation b{1e200 * (q_wb.conjugate() * r2.normalized()), 1e150 * r2, 1.0};
  const QMethodResult t = two_vector_attitude(a, b);
  ASSERT_EQ(t.status, QMethodStatus::kZeroVector);  // 1e-200 is zero next to 1e200
  const VectorObservation a2{1e-200 * (q_wb.conjugate() * r1), 1e5 * r1, 1.0};
  const VectorObservation b2{1e-190 * (q_wb.conjugate() * r2.normalized()), 1e-5 * r2, 1.0};
  const QMethodResult t2 = two_vector_attitude(a2, b2);
  ASSERT_EQ(t2.status, QMethodStatus::kOk);
  EXPECT_LT(attitude_angle(t2.q_wb, q_wb), 1e-12);
}

}  // namespace
}  // namespace imurig::est
