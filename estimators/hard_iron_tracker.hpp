// Online hard-iron estimate for a magnet fixed to the sensor: the field the magnetometer sees is
// then m = R_bw B + o with a constant body-frame offset o, so the samples lie on a sphere of
// radius ‖B‖ about o. A linear least-squares sphere fit (‖m‖² = 2 mᵀo + c, c = r² − ‖o‖²; e.g.
// Vasconcelos et al., "Geometric approach to strapdown magnetometer calibration in sensor frame",
// IEEE Trans. Aerosp. Electron. Syst. 47(2), 2011, for the batch form) runs on exponentially
// forgotten moments of the samples, so the fit costs a few operations per sample and a 4×4 solve
// every update_interval_s.
//
// The offset is accepted only when the fit can be trusted: the samples cover the sphere in all
// three directions (smallest over largest eigenvalue of their scatter ≥ min_coverage: one-axis
// rotation leaves the offset along the axis undetermined) and they fit a sphere (geometric RMS
// residual ≤ max_residual × radius: a field that varies in space, a magnet near the path, does
// not). Otherwise the last accepted offset stays (zero at start).
#pragma once

#include <Eigen/Core>

#include "estimators/types.hpp"

namespace imurig::est {

struct HardIronTrackerParams {
  double tau_s = 30.0;             // forgetting time constant of the moments, s
  double min_coverage = 0.1;       // λ_min / λ_max of the samples' scatter
  double max_residual = 0.03;      // geometric RMS residual / radius
  double update_interval_s = 0.2;  // time between fits, s
  double min_radius_uT = 5.0;      // a smaller sphere is no Earth field
};

class HardIronTracker {
 public:
  HardIronTracker() = default;
  explicit HardIronTracker(const HardIronTrackerParams& params) : params_(params) {}

  /// Adds one sample (µT, body frame) taken dt_s after the previous one.
  void add(const Vec3& mag_uT, double dt_s) noexcept;

  /// The accepted offset (zero until a fit is accepted), µT.
  const Vec3& offset() const noexcept { return offset_; }
  bool accepted() const noexcept { return accepted_; }
  /// Of the latest fit, accepted or not.
  double coverage() const noexcept { return coverage_; }
  double relative_residual() const noexcept { return residual_; }
  double radius_uT() const noexcept { return radius_; }

  void clear() noexcept { *this = HardIronTracker(params_); }

 private:
  void fit() noexcept;

  HardIronTrackerParams params_;
  // Exponentially weighted moments: Σw, Σw m, Σw m mᵀ, Σw y m, Σw y, Σw y² with y = ‖m‖².
  double w_ = 0.0;
  Vec3 s1_ = Vec3::Zero();
  Mat3 s2_ = Mat3::Zero();
  Vec3 sy_ = Vec3::Zero();
  double sy1_ = 0.0;
  double syy_ = 0.0;
  double cached_dt_ = -1.0;
  double cached_lambda_ = 1.0;
  double since_fit_s_ = 0.0;
  Vec3 offset_ = Vec3::Zero();
  bool accepted_ = false;
  double coverage_ = 0.0;
  double residual_ = 0.0;
  double radius_ = 0.0;
};

}  // namespace imurig::est
