#include "rig/analysis/hard_iron.hpp"

#include <algorithm>
#include <cmath>
#include <vector>

#include <Eigen/Eigenvalues>

#include <fmt/format.h>

namespace imurig::analysis {

namespace {

// A unit vector perpendicular to the unit vector n.
Vec3 perpendicular(const Vec3& n) {
  const Vec3 seed = std::abs(n.x()) < 0.9 ? Vec3::UnitX() : Vec3::UnitY();
  return n.cross(seed).normalized();
}

// The angle between two axes whatever their signs, degrees.
double axis_angle_deg(const Vec3& a, const Vec3& b) {
  const double c = std::abs(a.normalized().dot(b.normalized()));
  return std::acos(std::min(1.0, c)) * kRadToDeg;
}

// The plane the samples lie in: its normal (the scatter's direction of least variance) and the
// standard error of the normal's tilt, radians: the out-of-plane scatter σ⊥ = √(λ0/N) over the
// in-plane spread √λ1, as for the slope of a line fit.
struct FittedPlane {
  Vec3 normal;
  double tilt_sigma_rad;
};
FittedPlane fit_plane(const std::vector<Vec3>& samples) {
  Vec3 mean = Vec3::Zero();
  for (const Vec3& m : samples) mean += m;
  mean /= static_cast<double>(samples.size());
  Mat3 scatter = Mat3::Zero();
  for (const Vec3& m : samples) scatter += (m - mean) * (m - mean).transpose();
  const Eigen::SelfAdjointEigenSolver<Mat3> eig(scatter);  // eigenvalues ascending
  const Vec3 lambda = eig.eigenvalues().cwiseMax(0.0);
  const double n = static_cast<double>(samples.size());
  const double sigma = lambda(1) > 0.0 ? std::sqrt(lambda(0) / n / lambda(1)) : kPi;
  return {eig.eigenvectors().col(0).normalized(), sigma};
}

// An ellipse's soft iron is applied only when it stands out of its own noise: its largest
// deviation from the identity above this many standard errors. Applying an unresolved W adds its
// noise as heading error at twice the rotation frequency (a W entry off by 0.0012 is 0.07°); the
// error estimates assume white noise, so the threshold leaves room for correlated noise. A
// soft iron of 1 % on the paper's field and 13 turns is still over 20 standard errors.
constexpr double kSoftIronSignificance = 5.0;

bool soft_iron_resolved(const est::MagCalibration& ellipse) {
  const double deviation =
      (ellipse.soft_iron.topLeftCorner<2, 2>() - Eigen::Matrix2d::Identity()).cwiseAbs().maxCoeff();
  return deviation > kSoftIronSignificance * ellipse.quality.soft_iron_sigma;
}

}  // namespace

HardIronEstimate estimate_hard_iron_in_plane(const ImuRecording& recording, std::int64_t start_ns,
                                             std::int64_t end_ns, const Vec3& gyro_axis_s,
                                             const std::optional<Vec3>& gravity_s,
                                             const PlaneTolerances& tolerances) {
  HardIronEstimate out;
  std::vector<Vec3> samples;
  samples.reserve(recording.mag.size());
  for (const TriadSample& s : recording.mag) {
    if (s.t_ns >= start_ns && s.t_ns <= end_ns) samples.push_back(s.v);
  }
  out.points = samples.size();
  if (samples.size() < 3) {
    out.reason = "fewer than three magnetometer samples in the motion phase";
    return out;
  }
  const FittedPlane plane = fit_plane(samples);
  Vec3 n = plane.normal;
  if (n.dot(gyro_axis_s) < 0.0) n = -n;
  out.plane_normal_s = n;
  out.plane_tilt_sigma_deg = plane.tilt_sigma_rad * kRadToDeg;
  out.normal_to_gyro_axis_deg = axis_angle_deg(n, gyro_axis_s);
  if (gravity_s) out.normal_to_gravity_deg = axis_angle_deg(n, *gravity_s);
  // The samples are projected along the magnetometer's own plane, the one its circle lies in
  // whatever the turn of its axes against the gyro's. Its tilt noise moves the in-plane centre
  // by B_axial·ε (docs/calibration.md, "The plane"); the gyro axis and gravity only check it.

  // In-plane coordinates (u, v); the 2-D fits see them as x-y.
  const Vec3 u = perpendicular(n);
  const Vec3 v = n.cross(u);
  std::vector<Vec3> in_plane;
  in_plane.reserve(samples.size());
  for (const Vec3& m : samples) in_plane.emplace_back(u.dot(m), v.dot(m), 0.0);
  est::MagCalibration fit = est::calibrate_mag(in_plane, est::MagFitModel::kEllipse);
  std::string why_circle;
  if (!fit.ok()) {
    why_circle = "ellipse refused (" + fit.message + ")";
  } else if (!soft_iron_resolved(fit)) {
    why_circle = fmt::format(
        "soft iron not resolved (largest |W − I| {:.5f} ≤ {:g} standard errors of {:.5f})",
        (fit.soft_iron.topLeftCorner<2, 2>() - Eigen::Matrix2d::Identity()).cwiseAbs().maxCoeff(),
        kSoftIronSignificance, fit.quality.soft_iron_sigma);
  }
  if (!why_circle.empty()) {
    fit = est::calibrate_mag(in_plane, est::MagFitModel::kCircle);
    if (fit.ok()) fit.message = why_circle + ": circle";
  }
  out.calibration = fit;
  if (!fit.ok()) {
    out.reason = "circle fit refused in the plane of the motion phase (" +
                 std::string(est::to_string(fit.status)) + "): " + fit.message;
    return out;
  }
  Eigen::Matrix<double, 3, 2> basis;
  basis << u, v;
  out.offset_uT = basis * fit.hard_iron_uT.head<2>();
  const Eigen::Matrix2d w = fit.soft_iron.topLeftCorner<2, 2>();
  out.correction = n * n.transpose() + basis * w.inverse() * basis.transpose();
  out.radius_uT = fit.radius_uT;
  out.rms_residual_uT = fit.quality.rms_residual_uT;
  out.applied = true;

  if (out.normal_to_gyro_axis_deg > tolerances.max_normal_to_gyro_axis_deg) {
    out.plane_warning = fmt::format(
        "the magnetometer circle's axis is {:.2f}° from the gyro's rotation axis (tolerance "
        "{:g}°): a disturbed field or a mounting that moved",
        out.normal_to_gyro_axis_deg, tolerances.max_normal_to_gyro_axis_deg);
  }
  if (out.normal_to_gravity_deg > tolerances.max_normal_to_gravity_deg) {
    if (!out.plane_warning.empty()) out.plane_warning += "; ";
    out.plane_warning += fmt::format(
        "the magnetometer circle's axis is {:.2f}° from gravity at rest (tolerance {:g}°): the "
        "table is not level or the rotation is not about the vertical",
        out.normal_to_gravity_deg, tolerances.max_normal_to_gravity_deg);
  }
  return out;
}

HardIronEstimate estimate_hard_iron_ellipsoid(const ImuRecording& recording) {
  HardIronEstimate out;
  std::vector<Vec3> samples;
  samples.reserve(recording.mag.size());
  for (const TriadSample& s : recording.mag) samples.push_back(s.v);
  out.points = samples.size();
  out.calibration = est::calibrate_mag(samples, est::MagFitModel::kEllipsoid);
  if (!out.calibration.ok()) {
    out.reason = "ellipsoid fit refused (" + std::string(est::to_string(out.calibration.status)) +
                 "): " + out.calibration.message;
    return out;
  }
  out.offset_uT = out.calibration.hard_iron_uT;
  out.radius_uT = out.calibration.radius_uT;
  out.rms_residual_uT = out.calibration.quality.rms_residual_uT;
  // An offset smaller than the scatter the ellipsoid leaves unexplained (field disturbances, the
  // magnetometer's lag behind fast motion) is not resolved by it: on two real hand-held trials
  // (docs/calibration.md, "Hand-held recordings") removing such an offset made the heading worse.
  if (!(out.offset_uT.norm() > out.rms_residual_uT)) {
    out.reason = fmt::format(
        "ellipsoid offset {:.3f} µT is within the fit's rms residual {:.3f} µT: not resolved, "
        "left in",
        out.offset_uT.norm(), out.rms_residual_uT);
    return out;
  }
  out.applied = true;
  return out;
}

void remove_hard_iron(ImuRecording& recording, const HardIronEstimate& estimate) {
  if (!estimate.applied) return;
  for (TriadSample& s : recording.mag) s.v = estimate.correction * (s.v - estimate.offset_uT);
}

}  // namespace imurig::analysis
