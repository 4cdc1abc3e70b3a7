#include "rig/analysis/hard_iron.hpp"

#include <vector>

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

void remove_hard_iron(ImuRecording& recording, const HardIronEstimate& estimate) {
  if (!estimate.applied) return;
  for (TriadSample& s : recording.mag) s.v -= estimate.offset_uT;
}

}  // namespace imurig::analysis
