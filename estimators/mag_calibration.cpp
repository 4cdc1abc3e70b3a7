#include "estimators/mag_calibration.hpp"

#include <Eigen/LU>
#include <algorithm>
#include <array>
#include <charconv>
#include <cmath>
#include <vector>

#include "estimators/circle_fit.hpp"
#include "estimators/ellipse_fit.hpp"
#include "estimators/ellipsoid_fit.hpp"

namespace imurig::est {
namespace {

constexpr double kNaN = std::numeric_limits<double>::quiet_NaN();
constexpr int kArcSectors = 12;     // 30° sectors (docs/calibration.md, "Quality gates")
constexpr int kSphereBands = 6;     // equal-area bands: equal steps in u_z (Archimedes)
constexpr int kSphereSectors = 12;  // 30° in longitude: 72 cells of equal area

std::string num(double v, int significant = 4) {
  if (std::isnan(v)) return "nan";
  std::array<char, 64> buf{};
  const auto r = std::to_chars(buf.data(), buf.data() + buf.size(), v, std::chars_format::general,
                               significant);
  return std::string(buf.data(), r.ptr);
}

std::string deg(double rad) {
  return num(rad * kRadToDeg, 4) + "°";
}

// Collects failed gates: the first one sets the status, the message lists all of them.
class GateLog {
 public:
  void fail(MagCalStatus status, const std::string& text) {
    if (status_ == MagCalStatus::kOk) status_ = status;
    if (!message_.empty()) message_ += "; ";
    message_ += text;
  }
  void write(MagCalibration& out) const {
    out.status = status_;
    out.message = message_;
  }
  bool failed() const { return status_ != MagCalStatus::kOk; }

 private:
  MagCalStatus status_ = MagCalStatus::kOk;
  std::string message_;
};

const char* axis_name(int axis) {
  return axis == 0 ? "x" : axis == 1 ? "y" : "z";
}

std::size_t min_points(MagFitModel model, const MagGates& g) {
  switch (model) {
    case MagFitModel::kCircle:
      return g.min_points_circle;
    case MagFitModel::kEllipse:
      return g.min_points_ellipse;
    case MagFitModel::kEllipsoid:
      return g.min_points_ellipsoid;
  }
  return g.min_points_circle;
}

const char* min_points_gate(MagFitModel model) {
  switch (model) {
    case MagFitModel::kCircle:
      return "min_points_circle";
    case MagFitModel::kEllipse:
      return "min_points_ellipse";
    case MagFitModel::kEllipsoid:
      return "min_points_ellipsoid";
  }
  return "min_points";
}

// Count, finiteness and constant channels of the axes the model uses (x, y; and z in 3-D).
bool input_ok(std::span<const Vec3> samples, MagFitModel model, const MagGates& gates,
              GateLog& log) {
  const std::size_t need = std::max<std::size_t>(min_points(model, gates), 1);
  if (samples.size() < need) {
    log.fail(MagCalStatus::kTooFewPoints,
             std::to_string(samples.size()) + " magnetometer samples; the " +
                 std::string(to_string(model)) + " fit needs at least " + std::to_string(need) +
                 " (gate " + min_points_gate(model) + ")");
    return false;
  }
  const int dims = model == MagFitModel::kEllipsoid ? 3 : 2;
  for (std::size_t i = 0; i < samples.size(); ++i) {
    if (!samples[i].head(dims).allFinite()) {
      log.fail(MagCalStatus::kNonFinite,
               "magnetometer sample " + std::to_string(i) + " is not finite (NaN or infinite)");
      return false;
    }
  }
  std::string constant;
  for (int k = 0; k < dims; ++k) {
    const double first = samples.front()(k);
    const bool all_equal =
        std::all_of(samples.begin(), samples.end(), [&](const Vec3& s) { return s(k) == first; });
    if (all_equal) {
      if (!constant.empty()) constant += ", ";
      constant += std::string(axis_name(k)) + " = " + num(first, 6) + " µT";
    }
  }
  if (!constant.empty()) {
    log.fail(MagCalStatus::kConstantData,
             "magnetometer channel constant over all " + std::to_string(samples.size()) +
                 " samples (" + constant + "): a stuck channel or not magnetometer data");
    return false;
  }
  return true;
}

// Covered arc (2π minus the largest gap between the angles of consecutive points around the
// centre) and the occupied 30° sectors, from calibrated, centred points.
void arc_coverage(std::span<const Eigen::Vector2d> centred, MagQuality& q) {
  std::vector<double> angles;
  angles.reserve(centred.size());
  std::array<bool, kArcSectors> occupied{};
  for (const Eigen::Vector2d& p : centred) {
    if (p.squaredNorm() == 0.0) continue;
    const double a = std::atan2(p.y(), p.x());
    angles.push_back(a);
    const int sector =
        std::clamp(static_cast<int>((a + kPi) / (2.0 * kPi) * kArcSectors), 0, kArcSectors - 1);
    occupied[static_cast<std::size_t>(sector)] = true;
  }
  q.cells_total = kArcSectors;
  q.cells_occupied = static_cast<int>(std::count(occupied.begin(), occupied.end(), true));
  if (angles.empty()) {
    q.arc_rad = 0.0;
    return;
  }
  std::sort(angles.begin(), angles.end());
  double gap = angles.front() + 2.0 * kPi - angles.back();
  for (std::size_t i = 1; i < angles.size(); ++i) gap = std::max(gap, angles[i] - angles[i - 1]);
  q.arc_rad = 2.0 * kPi - gap;
}

// Occupied fraction of 72 equal-area cells of the directions of calibrated, centred points.
void sphere_coverage(std::span<const Vec3> centred, MagQuality& q) {
  std::array<bool, kSphereBands * kSphereSectors> occupied{};
  for (const Vec3& p : centred) {
    const double n = p.norm();
    if (!(n > 0.0)) continue;
    const Vec3 u = p / n;
    const int band =
        std::clamp(static_cast<int>((u.z() + 1.0) / 2.0 * kSphereBands), 0, kSphereBands - 1);
    const int sector = std::clamp(
        static_cast<int>((std::atan2(u.y(), u.x()) + kPi) / (2.0 * kPi) * kSphereSectors), 0,
        kSphereSectors - 1);
    occupied[static_cast<std::size_t>(band * kSphereSectors + sector)] = true;
  }
  q.cells_total = kSphereBands * kSphereSectors;
  q.cells_occupied = static_cast<int>(std::count(occupied.begin(), occupied.end(), true));
  q.sphere_coverage = static_cast<double>(q.cells_occupied) / q.cells_total;
}

// Gates shared by every model, on the metrics already in `out.quality`.
void common_gates(const MagCalibration& out, const MagCalOptions& options, GateLog& log) {
  const MagGates& g = options.gates;
  const MagQuality& q = out.quality;
  if (!(q.condition_number <= g.max_condition)) {
    log.fail(MagCalStatus::kIllConditioned,
             "condition number " + num(q.condition_number) + " > " + num(g.max_condition) +
                 " (gate max_condition): the samples do not determine the fit");
  }
  const double centre_sigma =
      q.hard_iron_sigma_uT.head(out.model == MagFitModel::kEllipsoid ? 3 : 2).maxCoeff();
  if (!(centre_sigma <= g.max_centre_sigma_ratio * out.radius_uT)) {
    log.fail(MagCalStatus::kUndetermined, "hard-iron standard error " + num(centre_sigma) +
                                              " µT > " + num(g.max_centre_sigma_ratio) +
                                              " × radius " + num(out.radius_uT) +
                                              " µT (gate max_centre_sigma_ratio)");
  }
  if (out.model != MagFitModel::kCircle && !(q.soft_iron_sigma <= g.max_soft_iron_sigma)) {
    log.fail(MagCalStatus::kUndetermined, "soft-iron standard error " + num(q.soft_iron_sigma) +
                                              " > " + num(g.max_soft_iron_sigma) +
                                              " (gate max_soft_iron_sigma)");
  }
  if (!(q.rms_ratio <= g.max_rms_ratio)) {
    log.fail(MagCalStatus::kPoorFit, "residual RMS " + num(q.rms_residual_uT) + " µT is " +
                                         num(q.rms_ratio) + " of the radius > " +
                                         num(g.max_rms_ratio) +
                                         " (gate max_rms_ratio): the samples are not on a " +
                                         std::string(to_string(out.model)));
  }
  if (std::isfinite(options.expected_radius_uT) &&
      !(std::abs(q.radius_mismatch) <= g.max_radius_mismatch)) {
    log.fail(MagCalStatus::kRadiusMismatch,
             "radius " + num(out.radius_uT) + " µT differs from the expected " +
                 num(options.expected_radius_uT) + " µT by " + num(100.0 * q.radius_mismatch, 3) +
                 " % (gate max_radius_mismatch " + num(100.0 * g.max_radius_mismatch, 3) + " %)");
  }
  if (!q.converged) {
    log.fail(MagCalStatus::kNotConverged, "Levenberg–Marquardt did not converge in " +
                                              std::to_string(q.iterations) + " iterations");
  }
}

void radius_metrics(MagCalibration& out, const MagCalOptions& options) {
  out.quality.radius_uT = out.radius_uT;
  out.quality.rms_ratio = out.quality.rms_residual_uT / out.radius_uT;
  out.quality.expected_radius_uT = options.expected_radius_uT;
  if (std::isfinite(options.expected_radius_uT) && options.expected_radius_uT > 0.0) {
    out.quality.radius_mismatch = out.radius_uT / options.expected_radius_uT - 1.0;
  }
}

void arc_gate(const MagCalibration& out, double min_arc_rad, const char* gate, GateLog& log) {
  if (!(out.quality.arc_rad >= min_arc_rad)) {
    log.fail(MagCalStatus::kShortArc,
             "covered arc " + deg(out.quality.arc_rad) + " < " + deg(min_arc_rad) + " (gate " +
                 gate + "): a short arc does not determine the " +
                 std::string(to_string(out.model)) + "; turn the table through a full turn");
  }
}

std::vector<Eigen::Vector2d> xy_of(std::span<const Vec3> samples) {
  std::vector<Eigen::Vector2d> xy;
  xy.reserve(samples.size());
  for (const Vec3& s : samples) xy.emplace_back(s.x(), s.y());
  return xy;
}

void calibrate_circle(std::span<const Vec3> samples, const MagCalOptions& options,
                      MagCalibration& out, GateLog& log) {
  const std::vector<Eigen::Vector2d> xy = xy_of(samples);
  const CircleFit fit = fit_circle_geometric(xy);
  if (fit.status != CircleFitStatus::kOk) {
    log.fail(MagCalStatus::kDegenerate,
             "circle fit: " + std::string(to_string(fit.status)) + " (x-y samples)");
    return;
  }
  out.hard_iron_uT = Vec3(fit.centre.x(), fit.centre.y(), 0.0);
  out.radius_uT = fit.radius;
  MagQuality& q = out.quality;
  q.rms_residual_uT = fit.rms_residual;
  q.condition_number = fit.condition_number;
  q.iterations = fit.iterations;
  q.converged = fit.converged;
  q.radius_sigma_uT = std::sqrt(fit.covariance(2, 2));
  q.hard_iron_sigma_uT =
      Vec3(std::sqrt(fit.covariance(0, 0)), std::sqrt(fit.covariance(1, 1)), kNaN);
  radius_metrics(out, options);
  std::vector<Eigen::Vector2d> centred = xy;
  for (Eigen::Vector2d& p : centred) p -= fit.centre;
  arc_coverage(centred, q);
  arc_gate(out, options.gates.min_arc_circle_rad, "min_arc_circle_rad", log);
  common_gates(out, options, log);
}

void calibrate_ellipse(std::span<const Vec3> samples, const MagCalOptions& options,
                       MagCalibration& out, GateLog& log) {
  const std::vector<Eigen::Vector2d> xy = xy_of(samples);
  const EllipseFit fit = fit_ellipse(xy);
  if (fit.status != EllipseFitStatus::kOk) {
    log.fail(MagCalStatus::kDegenerate,
             "ellipse fit: " + std::string(to_string(fit.status)) + " (x-y samples)");
    return;
  }
  out.hard_iron_uT = Vec3(fit.centre.x(), fit.centre.y(), 0.0);
  out.soft_iron.topLeftCorner<2, 2>() = fit.soft_iron;
  out.radius_uT = fit.radius;
  MagQuality& q = out.quality;
  q.rms_residual_uT = fit.rms_residual;
  q.condition_number = fit.condition_number;
  q.iterations = fit.iterations;
  q.converged = fit.converged;
  q.radius_sigma_uT = fit.radius_sigma;
  q.hard_iron_sigma_uT = Vec3(fit.centre_sigma.x(), fit.centre_sigma.y(), kNaN);
  q.soft_iron_sigma = fit.soft_iron_sigma.maxCoeff();
  radius_metrics(out, options);
  std::vector<Eigen::Vector2d> calibrated;
  calibrated.reserve(xy.size());
  for (const Eigen::Vector2d& p : xy) calibrated.push_back(fit.calibrate(p));
  arc_coverage(calibrated, q);
  arc_gate(out, options.gates.min_arc_ellipse_rad, "min_arc_ellipse_rad", log);
  common_gates(out, options, log);
}

void calibrate_ellipsoid(std::span<const Vec3> samples, const MagCalOptions& options,
                         MagCalibration& out, GateLog& log) {
  EllipsoidFitOptions fit_options;
  fit_options.min_thickness_ratio = options.gates.min_thickness_ratio;
  const EllipsoidFit fit = fit_ellipsoid(samples, fit_options);
  out.quality.thickness_ratio = fit.thickness_ratio;
  if (fit.status == EllipsoidFitStatus::kPlanar) {
    log.fail(MagCalStatus::kPlanar,
             "thickness ratio " + num(fit.thickness_ratio) + " < " +
                 num(options.gates.min_thickness_ratio) +
                 " (gate min_thickness_ratio): the samples lie in a plane, as from a one-axis "
                 "rotation, and do not determine the third axis; use the circle fit with a "
                 "flipped pair for the z offset");
    return;
  }
  if (fit.status != EllipsoidFitStatus::kOk) {
    log.fail(MagCalStatus::kDegenerate, "ellipsoid fit: " + std::string(to_string(fit.status)));
    return;
  }
  out.hard_iron_uT = fit.centre;
  out.soft_iron = fit.soft_iron;
  out.z_determined = true;
  out.radius_uT = fit.radius;
  MagQuality& q = out.quality;
  q.rms_residual_uT = fit.rms_residual;
  q.condition_number = fit.condition_number;
  q.iterations = fit.iterations;
  q.converged = fit.converged;
  q.radius_sigma_uT = fit.radius_sigma;
  q.hard_iron_sigma_uT = fit.centre_sigma;
  q.soft_iron_sigma = fit.soft_iron_sigma.maxCoeff();
  radius_metrics(out, options);
  std::vector<Vec3> calibrated;
  calibrated.reserve(samples.size());
  for (const Vec3& p : samples) calibrated.push_back(fit.calibrate(p));
  sphere_coverage(calibrated, q);
  if (!(q.sphere_coverage >= options.gates.min_sphere_coverage)) {
    log.fail(MagCalStatus::kPoorCoverage,
             "sphere coverage " + num(100.0 * q.sphere_coverage, 3) + " % (" +
                 std::to_string(q.cells_occupied) + " of " + std::to_string(q.cells_total) +
                 " cells) < " + num(100.0 * options.gates.min_sphere_coverage, 3) +
                 " % (gate min_sphere_coverage): turn the sensor through more orientations");
  }
  common_gates(out, options, log);
}

// Level of m_z over a run: the intercept of m_z = level + α cos φ + β sin φ, φ the angle around
// the x-y centre, with its standard error.
struct Level {
  double value = 0.0;
  double sigma = 0.0;
  bool ok = false;
};

Level z_level(std::span<const Vec3> samples, const Eigen::Vector2d& centre) {
  Eigen::Matrix3d ata = Eigen::Matrix3d::Zero();
  Eigen::Vector3d atb = Eigen::Vector3d::Zero();
  for (const Vec3& s : samples) {
    const double phi = std::atan2(s.y() - centre.y(), s.x() - centre.x());
    const Eigen::Vector3d row(1.0, std::cos(phi), std::sin(phi));
    ata.noalias() += row * row.transpose();
    atb += row * s.z();
  }
  const Eigen::FullPivLU<Eigen::Matrix3d> lu(ata);
  Level level;
  if (!lu.isInvertible() || samples.size() <= 3) return level;
  const Eigen::Vector3d x = lu.solve(atb);
  double sum_sq = 0.0;
  for (const Vec3& s : samples) {
    const double phi = std::atan2(s.y() - centre.y(), s.x() - centre.x());
    const double r = s.z() - (x(0) + x(1) * std::cos(phi) + x(2) * std::sin(phi));
    sum_sq += r * r;
  }
  const double sigma2 = sum_sq / static_cast<double>(samples.size() - 3);
  level.value = x(0);
  level.sigma = std::sqrt(sigma2 * lu.inverse()(0, 0));
  level.ok = std::isfinite(level.value) && std::isfinite(level.sigma);
  return level;
}

}  // namespace

std::string_view to_string(MagFitModel model) {
  switch (model) {
    case MagFitModel::kCircle:
      return "circle";
    case MagFitModel::kEllipse:
      return "ellipse";
    case MagFitModel::kEllipsoid:
      return "ellipsoid";
  }
  return "?";
}

std::optional<MagFitModel> parse_mag_fit_model(std::string_view name) {
  if (name == "circle") return MagFitModel::kCircle;
  if (name == "ellipse") return MagFitModel::kEllipse;
  if (name == "ellipsoid") return MagFitModel::kEllipsoid;
  return std::nullopt;
}

std::string_view to_string(MagCalStatus status) {
  switch (status) {
    case MagCalStatus::kOk:
      return "ok";
    case MagCalStatus::kTooFewPoints:
      return "too_few_points";
    case MagCalStatus::kNonFinite:
      return "non_finite";
    case MagCalStatus::kConstantData:
      return "constant_data";
    case MagCalStatus::kDegenerate:
      return "degenerate";
    case MagCalStatus::kPlanar:
      return "planar";
    case MagCalStatus::kShortArc:
      return "short_arc";
    case MagCalStatus::kPoorCoverage:
      return "poor_coverage";
    case MagCalStatus::kIllConditioned:
      return "ill_conditioned";
    case MagCalStatus::kUndetermined:
      return "undetermined";
    case MagCalStatus::kPoorFit:
      return "poor_fit";
    case MagCalStatus::kRadiusMismatch:
      return "radius_mismatch";
    case MagCalStatus::kNotConverged:
      return "not_converged";
    case MagCalStatus::kNotFlipped:
      return "not_flipped";
  }
  return "?";
}

MagCalibration calibrate_mag(std::span<const Vec3> samples, MagFitModel model,
                             const MagCalOptions& options) {
  MagCalibration out;
  out.model = model;
  out.quality.points = samples.size();
  GateLog log;
  if (input_ok(samples, model, options.gates, log)) {
    switch (model) {
      case MagFitModel::kCircle:
        calibrate_circle(samples, options, out, log);
        break;
      case MagFitModel::kEllipse:
        calibrate_ellipse(samples, options, out, log);
        break;
      case MagFitModel::kEllipsoid:
        calibrate_ellipsoid(samples, options, out, log);
        break;
    }
  }
  log.write(out);
  return out;
}

ZOffsetEstimate z_offset_from_flipped_pair(std::span<const Vec3> primary,
                                           std::span<const Vec3> flipped,
                                           const FlipEvidence& evidence,
                                           const MagCalOptions& options) {
  ZOffsetEstimate z;
  auto refuse = [&z](MagCalStatus status, std::string message) {
    z.status = status;
    z.message = std::move(message);
    return z;
  };
  const double min_fz = options.gates.min_flip_acc_z_mps2;
  if (evidence.acc_primary_mps2 && evidence.acc_flipped_mps2) {
    const double fz_p = evidence.acc_primary_mps2->z();
    const double fz_f = evidence.acc_flipped_mps2->z();
    if (!(std::abs(fz_p) >= min_fz) || !(std::abs(fz_f) >= min_fz)) {
      return refuse(MagCalStatus::kNotFlipped,
                    "accelerometer z is not along the vertical in both runs (mean f_z " +
                        num(fz_p) + " and " + num(fz_f) + " m/s², gate min_flip_acc_z_mps2 " +
                        num(min_fz) + "): the pair method needs sensor z along the table axis");
    }
    if ((fz_p > 0.0) == (fz_f > 0.0)) {
      return refuse(MagCalStatus::kNotFlipped,
                    "accelerometer z has the same sign in both runs (mean f_z " + num(fz_p) +
                        " and " + num(fz_f) + " m/s²): the second run is not flipped");
    }
  }
  const MagCalibration fit_p = calibrate_mag(primary, MagFitModel::kCircle, options);
  const MagCalibration fit_f = calibrate_mag(flipped, MagFitModel::kCircle, options);
  z.primary = fit_p.quality;
  z.flipped = fit_f.quality;
  if (!fit_p.ok()) return refuse(fit_p.status, "primary run: " + fit_p.message);
  if (!fit_f.ok()) return refuse(fit_f.status, "flipped run: " + fit_f.message);
  z.centre_primary_uT = fit_p.hard_iron_uT.head<2>();
  z.centre_flipped_uT = fit_f.hard_iron_uT.head<2>();
  z.centre_shift_uT = z.centre_flipped_uT - z.centre_primary_uT;
  // The z channel has not been checked by the 2-D fits.
  for (std::span<const Vec3> run : {primary, flipped}) {
    for (const Vec3& s : run) {
      if (!std::isfinite(s.z())) {
        return refuse(MagCalStatus::kNonFinite, "a magnetometer z sample is not finite");
      }
    }
  }
  const Level lp = z_level(primary, z.centre_primary_uT);
  const Level lf = z_level(flipped, z.centre_flipped_uT);
  if (!lp.ok || !lf.ok) {
    return refuse(MagCalStatus::kDegenerate, "the z level of a run could not be estimated");
  }
  z.level_primary_uT = lp.value;
  z.level_flipped_uT = lf.value;
  z.z_offset_uT = 0.5 * (lp.value + lf.value);
  z.z_offset_sigma_uT = 0.5 * std::hypot(lp.sigma, lf.sigma);
  z.half_difference_uT = 0.5 * (lf.value - lp.value);
  return z;
}

MagCalibration calibrate_mag_turntable(std::span<const Vec3> primary, std::span<const Vec3> flipped,
                                       MagFitModel model, const MagCalOptions& options,
                                       const FlipEvidence& evidence) {
  if (model == MagFitModel::kEllipsoid) {
    std::vector<Vec3> pooled(primary.begin(), primary.end());
    pooled.insert(pooled.end(), flipped.begin(), flipped.end());
    return calibrate_mag(pooled, model, options);
  }
  MagCalibration out = calibrate_mag(primary, model, options);
  if (flipped.empty() || !out.ok()) return out;
  ZOffsetEstimate z = z_offset_from_flipped_pair(primary, flipped, evidence, options);
  if (!z.ok()) {
    out.status = z.status;
    out.message = "flipped pair: " + z.message;
  } else {
    out.hard_iron_uT.z() = z.z_offset_uT;
    out.quality.hard_iron_sigma_uT.z() = z.z_offset_sigma_uT;
    out.z_determined = true;
  }
  out.z_pair = std::move(z);
  return out;
}

}  // namespace imurig::est
