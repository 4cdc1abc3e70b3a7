#include "estimators/qmethod.hpp"

#include <Eigen/Eigenvalues>
#include <algorithm>
#include <array>
#include <cmath>

namespace imurig::est {
namespace {

constexpr double kZeroRelTol = 1e-12;     // "zero" relative to the largest vector of its kind
constexpr double kParallelSinTol = 1e-6;  // |sin| of the angle below which two directions are ∥

// Magnitude measure that cannot overflow: the largest component (within √3 of the norm).
double magnitude(const Vec3& v) {
  return v.cwiseAbs().maxCoeff();
}

// Unit vector of a finite, non-zero v, scaled by its largest component first so that neither
// 1e-200 nor 1e200 components under- or overflow in the norm.
Vec3 direction(const Vec3& v) {
  const Vec3 s = v / magnitude(v);
  return s / s.norm();
}

Quat canonical(Quat q) {
  q.normalize();
  if (q.w() < 0.0) q = Quat(-q.w(), -q.x(), -q.y(), -q.z());
  return q;
}

QMethodResult failure(QMethodStatus status) {
  QMethodResult r;
  r.status = status;
  return r;
}

// Input checks shared by both solvers, in a fixed order of precedence: too few, non-finite,
// negative weight, zero vector, fewer than two positive weights, all directions parallel.
// Several passes over the span instead of a copy keep it allocation-free for any n.
QMethodStatus check(std::span<const VectorObservation> obs) {
  if (obs.size() < 2) return QMethodStatus::kTooFewVectors;
  double max_body = 0.0;
  double max_ref = 0.0;
  std::size_t positive = 0;
  for (const VectorObservation& o : obs) {
    if (!o.body.allFinite() || !o.reference.allFinite() || !std::isfinite(o.weight)) {
      return QMethodStatus::kNonFinite;
    }
    if (o.weight < 0.0) return QMethodStatus::kNegativeWeight;
    max_body = std::max(max_body, magnitude(o.body));
    max_ref = std::max(max_ref, magnitude(o.reference));
    if (o.weight > 0.0) ++positive;
  }
  for (const VectorObservation& o : obs) {
    const double mb = magnitude(o.body);
    const double mr = magnitude(o.reference);
    if (mb == 0.0 || mb < kZeroRelTol * max_body || mr == 0.0 || mr < kZeroRelTol * max_ref) {
      return QMethodStatus::kZeroVector;
    }
  }
  if (positive < 2) return QMethodStatus::kTooFewVectors;

  // The solution is unique only if the weighted body directions span more than one line, and so
  // do the reference directions (otherwise any rotation about that line is equally optimal).
  const VectorObservation* first = nullptr;
  bool body_spread = false;
  bool ref_spread = false;
  for (const VectorObservation& o : obs) {
    if (o.weight <= 0.0) continue;
    if (first == nullptr) {
      first = &o;
      continue;
    }
    body_spread =
        body_spread || direction(first->body).cross(direction(o.body)).norm() >= kParallelSinTol;
    ref_spread = ref_spread || direction(first->reference).cross(direction(o.reference)).norm() >=
                                   kParallelSinTol;
  }
  if (!body_spread || !ref_spread) return QMethodStatus::kParallelVectors;
  return QMethodStatus::kOk;
}

}  // namespace

QMethodResult davenport_q_method(std::span<const VectorObservation> observations) noexcept {
  const QMethodStatus status = check(observations);
  if (status != QMethodStatus::kOk) return failure(status);

  // Attitude profile matrix B = Σ a_i b_i r_iᵀ (normalised vectors) and λ0 = Σ a_i.
  Mat3 b_mat = Mat3::Zero();
  double lambda0 = 0.0;
  for (const VectorObservation& o : observations) {
    if (o.weight <= 0.0) continue;
    b_mat += o.weight * direction(o.body) * direction(o.reference).transpose();
    lambda0 += o.weight;
  }
  b_mat /= lambda0;  // scaling K leaves its eigenvectors unchanged and keeps ‖K‖ ≤ 1

  // Davenport's K for the Hamilton quaternion q_wb = [w, v] (scalar first). With
  // R_bw = R(q_wb)ᵀ = (w² − vᵀv) I + 2 v vᵀ − 2 w [v]×, the gain function tr(R_bw Bᵀ) equals
  // qᵀ K q with
  //   K = [ σ   zᵀ      ]    σ = tr B,  S = B + Bᵀ,  z = [B23 − B32, B31 − B13, B12 − B21]ᵀ,
  //       [ z   S − σ I ]
  // i.e. Shuster's K re-ordered scalar first (his passive quaternion of R_bw is our active q_wb).
  const double sigma = b_mat.trace();
  const Vec3 z(b_mat(1, 2) - b_mat(2, 1), b_mat(2, 0) - b_mat(0, 2), b_mat(0, 1) - b_mat(1, 0));
  Eigen::Matrix4d k;
  k(0, 0) = sigma;
  k.block<3, 1>(1, 0) = z;
  k.block<1, 3>(0, 1) = z.transpose();
  k.block<3, 3>(1, 1) = b_mat + b_mat.transpose() - sigma * Mat3::Identity();

  const Eigen::SelfAdjointEigenSolver<Eigen::Matrix4d> eig(k);
  if (eig.info() != Eigen::Success) return failure(QMethodStatus::kNonFinite);
  // Eigenvalues are sorted ascending: the last one is λmax / λ0.
  const Eigen::Vector4d e = eig.eigenvectors().col(3);
  QMethodResult r;
  r.q_wb = canonical(Quat(e(0), e(1), e(2), e(3)));
  r.loss = std::max(0.0, lambda0 * (1.0 - eig.eigenvalues()(3)));
  r.status = QMethodStatus::kOk;
  return r;
}

QMethodResult two_vector_attitude(const VectorObservation& a, const VectorObservation& b) noexcept {
  const std::array<VectorObservation, 2> pair{a, b};
  const QMethodStatus status = check(pair);
  if (status != QMethodStatus::kOk) return failure(status);

  const double a1 = a.weight;
  const double a2 = b.weight;
  const double lambda0 = a1 + a2;
  const Vec3 b1 = direction(a.body);
  const Vec3 b2 = direction(b.body);
  const Vec3 r1 = direction(a.reference);
  const Vec3 r2 = direction(b.reference);

  // Third TRIAD axes: the optimum maps r̂3 = r1×r2/|·| exactly onto b̂3 = b1×b2/|·|.
  const Vec3 cross_b = b1.cross(b2);
  const Vec3 cross_r = r1.cross(r2);
  const double sin_b = cross_b.norm();  // > 1e-6, checked above
  const double sin_r = cross_r.norm();
  const double cos_b = b1.dot(b2);
  const double cos_r = r1.dot(r2);
  const Vec3 b3 = cross_b / sin_b;
  const Vec3 r3 = cross_r / sin_r;

  // A0 (r̂1→b̂1, r̂3→b̂3) puts r2 at the angle θ_r from b1 about b̂3, where b2 sits at θ_b, so the
  // signed angle from A0 r2 to b2 about b̂3 is δ = θ_b − θ_r. Rotating A0 by φ about b̂3 gives the
  // gain a1 cos φ + a2 cos(δ − φ), maximal at φ = atan2(a2 sin δ, a1 + a2 cos δ).
  const double sin_d = sin_b * cos_r - cos_b * sin_r;
  const double cos_d = cos_b * cos_r + sin_b * sin_r;
  const double delta = std::atan2(sin_d, cos_d);
  const double phi = std::atan2(a2 * std::sin(delta), a1 + a2 * std::cos(delta));

  // Optimal R_bw maps r̂1 → b̂1' = Rot(b̂3, φ) b̂1, r̂3 → b̂3, so
  // R_bw = [b̂1', b̂3, b̂1'×b̂3] [r̂1, r̂3, r̂1×r̂3]ᵀ and R_wb is its transpose.
  const Vec3 b1p = std::cos(phi) * b1 + std::sin(phi) * b3.cross(b1);
  Mat3 body_frame;
  body_frame << b1p, b3, b1p.cross(b3);
  Mat3 ref_frame;
  ref_frame << r1, r3, r1.cross(r3);
  const Mat3 r_wb = ref_frame * body_frame.transpose();

  // λmax = √(a1² + a2² + 2 a1 a2 cos δ) = λ0 √(1 − 4 n1 n2 s²) with n_i = a_i / λ0 and
  // s = sin(δ/2); the loss λ0 − λmax is written without the cancellation:
  // λ0 · 4 n1 n2 s² / (1 + √(1 − 4 n1 n2 s²)).
  const double s = std::sin(0.5 * delta);
  const double four_n1n2s2 = 4.0 * (a1 / lambda0) * (a2 / lambda0) * s * s;
  const double root = std::sqrt(std::max(0.0, 1.0 - four_n1n2s2));

  QMethodResult r;
  r.q_wb = canonical(Quat(r_wb));
  r.loss = lambda0 * four_n1n2s2 / (1.0 + root);
  r.status = QMethodStatus::kOk;
  return r;
}

}  // namespace imurig::est
