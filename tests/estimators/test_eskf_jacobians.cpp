// Numerical checks of every ESKF model Jacobian (eskf_models.hpp) against central finite
// differences ON THE MANIFOLD: the attitude is perturbed as q ⊗ Exp(ε e_i) (local error,
// Solà 2017 §5.3.1), the bias as b + ε e_i, the lever arm as r + ε e_i, at random states.
// Also checks the block/sequential Kalman correction against the textbook block formula.
#include <gtest/gtest.h>

#include <Eigen/Eigenvalues>
#include <random>

#include "estimators/eskf_common.hpp"
#include "estimators/eskf_models.hpp"
#include "estimators/quaternion.hpp"

namespace imurig::est {
namespace {

namespace m = eskf_models;

constexpr double kEps = 1e-6;  // finite-difference step (central: truncation ~ε², rounding ~1e-10)
constexpr double kTol = 1e-6;  // per Jacobian entry: far above the differences' error, far below
                               // any wrong term (docs/development.md, "Test policy")

class Rng {
 public:
  explicit Rng(std::uint64_t seed) : engine_(seed) {}
  double uniform(double lo, double hi) {
    return std::uniform_real_distribution<double>(lo, hi)(engine_);
  }
  Vec3 vec(double scale) { return Vec3(uniform(-1, 1), uniform(-1, 1), uniform(-1, 1)) * scale; }
  Quat quat() {
    Vec3 v = vec(1.0);
    if (v.norm() < 1e-3) v = Vec3::UnitX();
    return quat_exp(v.normalized() * uniform(0.0, 3.1));
  }

 private:
  std::mt19937_64 engine_;
};

Quat perturb(const Quat& q, int i, double eps) {
  return (q * quat_exp(eps * Vec3::Unit(i))).normalized();
}

// Central difference of a vector function of the local attitude error.
template <class F>
Mat3 fd_theta(const Quat& q, F&& f) {
  Mat3 j;
  for (int i = 0; i < 3; ++i)
    j.col(i) = (f(perturb(q, i, kEps)) - f(perturb(q, i, -kEps))) / (2 * kEps);
  return j;
}

// Central difference of a vector function of a Vec3 argument.
template <class F>
Mat3 fd_vec(const Vec3& x, F&& f) {
  Mat3 j;
  for (int i = 0; i < 3; ++i) {
    j.col(i) = (f(Vec3(x + kEps * Vec3::Unit(i))) - f(Vec3(x - kEps * Vec3::Unit(i)))) / (2 * kEps);
  }
  return j;
}

TEST(EskfModels, RotationStepMatchesQuaternionHelpers) {
  Rng rng(1);
  // Series branch (< 0.1 rad), around its switch, and the sin/cos branch.
  for (double scale : {1e-9, 1e-4, 0.02, 0.0999, 0.1001, 0.5, 2.0}) {
    for (int k = 0; k < 20; ++k) {
      Vec3 phi = rng.vec(1.0);
      phi *= scale / phi.norm();
      const m::RotationStep s = m::rotation_step(phi);
      const Quat q = quat_exp(phi);
      EXPECT_LT((s.dq.coeffs() - q.coeffs()).norm(), 1e-15) << scale;
      EXPECT_LT((m::exp_quat(phi).coeffs() - q.coeffs()).norm(), 1e-15) << scale;
      EXPECT_LT((s.rotation - rot_exp(phi)).norm(), 1e-14) << scale;
      // quaternion.hpp's right_jacobian uses the closed form down to 1e-6 rad, where 1 − cos a
      // cancels (≈ 1e−12 absolute at 1e−4 rad); rotation_step's series does not.
      EXPECT_LT((s.right_jacobian - right_jacobian(phi)).norm(), 1e-11) << scale;
    }
  }
}

TEST(EskfModels, PropagationErrorTransitionMatchesFiniteDifferences) {
  // Discrete error transition of one gyro step: δx' = F δx, found by propagating a perturbed
  // true state (q ⊗ Exp(δθ), b + δb) and the nominal state with the same measured rate and
  // reading δθ' = Log(q'⁻¹ q_t'), δb' = b_t' − b'.
  Rng rng(2);
  for (int k = 0; k < 50; ++k) {
    const Quat q = rng.quat();
    const Vec3 b = rng.vec(0.05);
    const Vec3 w_m = rng.vec(k < 25 ? 1.0 : 8.0);  // up to ~8 rad/s: ω dt up to 0.14 rad
    const double dt = rng.uniform(0.001, 0.02);

    const auto step_error = [&](const Vec3& dtheta, const Vec3& dbias) {
      const Quat q_nom = m::propagate_attitude(q, m::rotation_step((w_m - b) * dt));
      const Quat q_true = (q * quat_exp(dtheta)) * quat_exp((w_m - b - dbias) * dt);
      Eigen::Matrix<double, 6, 1> e;
      e << quat_log(q_nom.conjugate() * q_true), dbias;
      return e;
    };
    Eigen::Matrix<double, 6, 6> f_num;
    for (int i = 0; i < 6; ++i) {
      Vec3 dth = Vec3::Zero();
      Vec3 db = Vec3::Zero();
      (i < 3 ? dth : db)[i % 3] = kEps;
      f_num.col(i) = (step_error(dth, db) - step_error(-dth, -db)) / (2 * kEps);
    }
    const m::ErrorTransition f = m::error_transition(m::rotation_step((w_m - b) * dt), dt);
    Eigen::Matrix<double, 6, 6> f_ana = Eigen::Matrix<double, 6, 6>::Identity();
    f_ana.topLeftCorner<3, 3>() = f.theta_theta;
    f_ana.topRightCorner<3, 3>() = f.theta_bias;
    EXPECT_LT((f_num - f_ana).cwiseAbs().maxCoeff(), kTol) << "case " << k;
  }
}

TEST(EskfModels, AccelerometerDirectionJacobian) {
  // eskf: â = −R(q)ᵀ e3, H_θ = [h_a]×.
  Rng rng(3);
  for (int k = 0; k < 50; ++k) {
    const Quat q = rng.quat();
    const Mat3 num = fd_theta(q, [](const Quat& qq) { return m::gravity_direction(qq); });
    EXPECT_LT((num - m::gravity_direction_jacobian(q)).cwiseAbs().maxCoeff(), kTol);
    EXPECT_LT((m::gravity_direction(q) - (-(q.conjugate() * Vec3::UnitZ()))).norm(), 1e-15);
  }
}

TEST(EskfModels, MagnetometerDirectionJacobian) {
  // eskf: h_B = R(q)ᵀ B̂0, H_θ = [h_B]×.
  Rng rng(4);
  const Vec3 b0 = Vec3(5.0, 8.0, 18.5).normalized();
  for (int k = 0; k < 50; ++k) {
    const Quat q = rng.quat();
    const Mat3 num = fd_theta(q, [&](const Quat& qq) { return m::field_direction(qq, b0); });
    EXPECT_LT((num - m::field_direction_jacobian(q, b0)).cwiseAbs().maxCoeff(), kTol);
  }
}

TEST(EskfModels, UnnormalisedAccelerometerJacobian) {
  // eskf-adaptive: h = −g R(q)ᵀ e3 (lever model with r = 0), H_θ = [h]×, H_b = 0.
  Rng rng(5);
  for (int k = 0; k < 50; ++k) {
    const Quat q = rng.quat();
    const Vec3 w = rng.vec(5.0);
    const Vec3 zero = Vec3::Zero();
    const Mat3 num = fd_theta(
        q, [&](const Quat& qq) { return m::lever_specific_force(qq, w, zero, zero, kGravity); });
    const m::LeverJacobians j = m::lever_jacobians(q, w, zero, zero, kGravity);
    EXPECT_LT((num - j.theta).cwiseAbs().maxCoeff(), kTol * kGravity);
    EXPECT_LT((j.theta - skew(kGravity * m::gravity_direction(q))).norm(), 1e-14);
    EXPECT_EQ(j.bias.norm(), 0.0);
  }
}

TEST(EskfModels, LeverArmAccelerometerJacobians) {
  // eskf-lever: h = −g Rᵀe3 + ω×(ω×r) + ω̇×r, ω = ω_m − b (so ∂/∂b = −∂/∂ω; ω̇ is a difference
  // of bias-corrected rates, in which the bias cancels).
  Rng rng(6);
  for (int k = 0; k < 50; ++k) {
    const Quat q = rng.quat();
    const Vec3 w_m = rng.vec(7.0);
    const Vec3 b = rng.vec(0.05);
    const Vec3 wd = rng.vec(4.0);
    const Vec3 r = rng.vec(0.3);
    const auto h = [&](const Quat& qq, const Vec3& bb, const Vec3& rr) {
      return m::lever_specific_force(qq, w_m - bb, wd, rr, kGravity);
    };
    const m::LeverJacobians j = m::lever_jacobians(q, w_m - b, wd, r, kGravity);
    const Mat3 n_theta = fd_theta(q, [&](const Quat& qq) { return h(qq, b, r); });
    const Mat3 n_bias = fd_vec(b, [&](const Vec3& bb) { return h(q, bb, r); });
    const Mat3 n_lever = fd_vec(r, [&](const Vec3& rr) { return h(q, b, rr); });
    EXPECT_LT((n_theta - j.theta).cwiseAbs().maxCoeff(), kTol * kGravity) << k;
    EXPECT_LT((n_bias - j.bias).cwiseAbs().maxCoeff(), kTol) << k;
    EXPECT_LT((n_lever - j.lever).cwiseAbs().maxCoeff(), kTol) << k;
  }
}

TEST(EskfModels, HeadingJacobianExactAndHeadingOnly) {
  Rng rng(7);
  const Vec3 b0(5.0, 8.0, 18.5);
  for (int k = 0; k < 50; ++k) {
    const Quat q_true = rng.quat();
    const Vec3 mag = q_true.conjugate() * b0 + rng.vec(0.5);  // body-frame field
    const Quat q = (q_true * quat_exp(rng.vec(0.2))).normalized();
    const auto psi = [&](const Quat& qq) { return m::measured_heading(qq, mag); };
    // The exact derivative (tilt leakage included) against central differences.
    Eigen::RowVector3d num;
    for (int i = 0; i < 3; ++i) {
      num[i] = m::wrap_pi(psi(perturb(q, i, kEps)) - psi(perturb(q, i, -kEps))) / (2 * kEps);
    }
    EXPECT_LT((num - m::measured_heading_jacobian(q, mag)).cwiseAbs().maxCoeff(), kTol) << k;

    // Heading-only H = e3ᵀ R: exact along the world vertical (δθ = ε Rᵀ e3 turns the heading by
    // exactly ε), zero along the world horizontal by construction.
    const Eigen::RowVector3d h = m::heading_jacobian(q);
    const Vec3 down_body = q.conjugate() * Vec3::UnitZ();
    const double d_num = m::wrap_pi(psi((q * quat_exp(kEps * down_body)).normalized()) -
                                    psi((q * quat_exp(-kEps * down_body)).normalized())) /
                         (2 * kEps);
    EXPECT_NEAR(d_num, 1.0, kTol);
    EXPECT_NEAR(h.dot(down_body), 1.0, 1e-14);
    EXPECT_NEAR(m::measured_heading_jacobian(q, mag).dot(down_body), 1.0, 1e-12);
    for (int axis = 0; axis < 2; ++axis) {
      const Vec3 u_world = Vec3::Unit(axis);
      EXPECT_NEAR(h.dot(q.conjugate() * u_world), 0.0, 1e-14);
    }
  }
}

TEST(EskfModels, WrapPi) {
  EXPECT_DOUBLE_EQ(m::wrap_pi(0.5), 0.5);
  EXPECT_DOUBLE_EQ(m::wrap_pi(kPi), kPi);
  EXPECT_NEAR(m::wrap_pi(-kPi), kPi, 1e-15);
  EXPECT_NEAR(m::wrap_pi(3 * kPi + 0.25), -kPi + 0.25, 1e-12);
  EXPECT_NEAR(m::wrap_pi(-7.0), -7.0 + 2 * kPi, 1e-12);
}

// The sequential correction of eskf_detail::kalman_correct equals the textbook block update
// K = PHᵀ(HPHᵀ + rI)⁻¹, δx = K y, P − K H P, followed by injection and G P Gᵀ.
template <int N, int M, int C>
void check_correction(const eskf_detail::Measurement<N, M, C>& z,
                      const Eigen::Matrix<double, M, C>& h, const EskfStateT<N>& before, double r) {
  using MatN = Eigen::Matrix<double, N, N>;
  Eigen::Matrix<double, M, N> hf = Eigen::Matrix<double, M, N>::Zero();
  hf.template leftCols<C>() = h;
  const MatN& p = before.covariance;
  const Eigen::Matrix<double, M, M> s =
      hf * p * hf.transpose() + r * Eigen::Matrix<double, M, M>::Identity();
  const Eigen::Matrix<double, N, M> k = p * hf.transpose() * s.inverse();
  const Eigen::Matrix<double, N, 1> dx = k * z.y;
  MatN p_ref = p - k * hf * p;
  MatN g = MatN::Identity();
  g.template topLeftCorner<3, 3>() -= 0.5 * skew(dx.template head<3>());
  p_ref = g * p_ref * g.transpose();

  EskfStateT<N> after = before;
  Diagnostics diag;
  const EskfBaseParams params;
  ASSERT_TRUE(eskf_detail::kalman_correct(after, diag, params, p, z, r, eskf_detail::kNoInflation));
  const Quat q_ref = (before.q_wb * quat_exp(dx.template head<3>())).normalized();
  EXPECT_LT(attitude_angle(after.q_wb, q_ref), 1e-12);
  EXPECT_LT((after.gyro_bias - before.gyro_bias - dx.template segment<3>(3)).norm(), 1e-12);
  if constexpr (N == 9) {
    EXPECT_LT((after.lever_arm - before.lever_arm - dx.template tail<3>()).norm(), 1e-12);
  }
  EXPECT_LT((after.covariance - p_ref).cwiseAbs().maxCoeff(), 1e-12 * p.cwiseAbs().maxCoeff());
  EXPECT_EQ((after.covariance - after.covariance.transpose()).cwiseAbs().maxCoeff(), 0.0);
  EXPECT_EQ(diag.sticky_flags, 0u);
}

template <int N>
Eigen::Matrix<double, N, N> random_spd(Rng& rng) {
  Eigen::Matrix<double, N, N> a;
  for (int i = 0; i < N; ++i) {
    for (int j = 0; j < N; ++j) a(i, j) = rng.uniform(-0.1, 0.1);
  }
  return a * a.transpose() + 1e-3 * Eigen::Matrix<double, N, N>::Identity();
}

TEST(EskfCorrection, SequentialRowsEqualBlockUpdate) {
  Rng rng(8);
  for (int k = 0; k < 20; ++k) {
    // eskf / eskf-adaptive direction update: H_θ = [h]× processed as two rows.
    EskfStateT<6> s6;
    s6.q_wb = rng.quat();
    s6.gyro_bias = rng.vec(0.01);
    s6.covariance = random_spd<6>(rng);
    const Vec3 h = rng.vec(1.0);
    const Vec3 y = rng.vec(0.02);
    const auto z6 = eskf_detail::direction_measurement<6>(s6.covariance, h, y);
    // The projected two-row system must give the same result as the full 3-row one.
    const Mat3 hx = skew(h);
    const auto z3 = eskf_detail::measurement<6, 3, 3>(s6.covariance, hx, y);
    const double r = 2e-4;
    check_correction<6, 3, 3>(z3, hx, s6, r);
    EskfStateT<6> a = s6;
    EskfStateT<6> b = s6;
    Diagnostics d;
    const EskfBaseParams params;
    ASSERT_TRUE(
        eskf_detail::kalman_correct(a, d, params, s6.covariance, z6, r, eskf_detail::kNoInflation));
    ASSERT_TRUE(
        eskf_detail::kalman_correct(b, d, params, s6.covariance, z3, r, eskf_detail::kNoInflation));
    EXPECT_LT(attitude_angle(a.q_wb, b.q_wb), 1e-12);
    EXPECT_LT((a.covariance - b.covariance).cwiseAbs().maxCoeff(), 1e-12);
    EXPECT_NEAR(z6.hph_trace, z3.hph_trace, 1e-12);

    // eskf-lever: full 3×9 H.
    EskfStateT<9> s9;
    s9.q_wb = rng.quat();
    s9.lever_arm = rng.vec(0.1);
    s9.covariance = random_spd<9>(rng);
    Eigen::Matrix<double, 3, 9> h9;
    for (int i = 0; i < 3; ++i) {
      for (int j = 0; j < 9; ++j) h9(i, j) = rng.uniform(-3, 3);
    }
    const Vec3 y9 = rng.vec(0.1);
    check_correction<9, 3, 9>(eskf_detail::measurement<9, 3, 9>(s9.covariance, h9, y9), h9, s9,
                              5e-3);

    // Heading update: one row on θ.
    const Eigen::RowVector3d hr = m::heading_jacobian(s9.q_wb);
    Eigen::Matrix<double, 1, 1> yr;
    yr(0) = 0.01;
    check_correction<9, 1, 3>(eskf_detail::measurement<9, 1, 3>(s9.covariance, hr, yr), hr, s9,
                              1e-3);
  }
}

}  // namespace
}  // namespace imurig::est
