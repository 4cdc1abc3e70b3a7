#include "rig/analysis/hard_iron.hpp"

#include <vector>

#include <fmt/format.h>

namespace imurig::analysis {

HardIronEstimate estimate_hard_iron_xy(const ImuRecording& recording, std::int64_t start_ns,
                                       std::int64_t end_ns) {
  HardIronEstimate out;
  std::vector<Vec3> samples;
  samples.reserve(recording.mag.size());
  for (const TriadSample& s : recording.mag) {
    if (s.t_ns >= start_ns && s.t_ns <= end_ns) samples.push_back(s.v);
  }
  out.points = samples.size();
  if (samples.empty()) {
    out.reason = "no magnetometer samples in the motion phase";
    return out;
  }
  out.calibration = est::calibrate_mag(samples, est::MagFitModel::kCircle);
  if (!out.calibration.ok()) {
    out.reason = "circle fit refused on the motion phase (" +
                 std::string(est::to_string(out.calibration.status)) +
                 "): " + out.calibration.message;
    return out;
  }
  out.offset_uT = Vec3(out.calibration.hard_iron_uT.x(), out.calibration.hard_iron_uT.y(), 0.0);
  out.radius_uT = out.calibration.radius_uT;
  out.rms_residual_uT = out.calibration.quality.rms_residual_uT;
  out.applied = true;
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
  for (TriadSample& s : recording.mag) s.v -= estimate.offset_uT;
}

}  // namespace imurig::analysis
