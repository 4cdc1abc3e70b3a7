// Attitude from vector observations: Wahba's problem solved by Davenport's q-method, plus the
// closed-form optimum for exactly two observations (the Mahony filters' hot path).
//
// Wahba convention (paper eq. (3), Markley & Mortari 2000): b_i = R_bw r_i, cost
//   L(R) = ½ Σ a_i ‖b_i − R r_i‖²,
// with b_i measured in the body frame and r_i the same direction in the world frame (NED). Vectors
// are normalised inside, so only directions matter; the result is returned as q_wb (the conjugate
// of the quaternion of the optimal R_bw).
#pragma once

#include <span>

#include "estimators/types.hpp"

namespace imurig::est {

struct VectorObservation {
  Vec3 body = Vec3::Zero();       // measured direction, body frame (any scale)
  Vec3 reference = Vec3::Zero();  // the same direction in the world frame (any scale)
  double weight = 1.0;            // a_i ≥ 0, usually 1/σ_i² of the normalised vector
};

enum class QMethodStatus {
  kOk,
  kTooFewVectors,    // fewer than two observations with positive weight
  kNonFinite,        // NaN or ±inf in a vector or weight
  kZeroVector,       // a vector of norm < 1e-12 × the largest of its kind (body / reference)
  kNegativeWeight,   // a weight < 0
  kParallelVectors,  // all body (or all reference) directions parallel: rotation about them free
};

struct QMethodResult {
  Quat q_wb = Quat::Identity();  // optimal attitude; identity unless status == kOk
  double loss = 0.0;             // λ0 − λmax = min L with normalised vectors; 0 unless kOk
  QMethodStatus status = QMethodStatus::kOk;
};

/// Davenport's q-method: the optimal quaternion is the eigenvector of the largest eigenvalue of
/// Davenport's 4×4 matrix K (Markley & Mortari 2000, §q-method). Any number of observations; no
/// heap allocation (fixed-size eigen solver). Returned with q_wb.w() ≥ 0.
QMethodResult davenport_q_method(std::span<const VectorObservation> observations) noexcept;

/// The same optimum for exactly two observations in closed form (no eigen solver): the optimal
/// rotation maps r1×r2 exactly onto b1×b2, so it is the TRIAD frame r̂1→b̂1, r̂3→b̂3 followed by a
/// rotation about b̂3 that splits the in-plane misfit by the weights. Matches
/// davenport_q_method to rounding (quaternion up to sign, and the loss). Returned with w ≥ 0.
QMethodResult two_vector_attitude(const VectorObservation& a, const VectorObservation& b) noexcept;

}  // namespace imurig::est
