#include "rig/analysis/hard_iron.hpp"

#include <vector>

#include "estimators/circle_fit.hpp"

namespace imurig::analysis {

HardIronEstimate estimate_hard_iron_xy(const ImuRecording& recording, std::int64_t start_ns,
                                       std::int64_t end_ns) {
  HardIronEstimate out;
  std::vector<Eigen::Vector2d> points;
  points.reserve(recording.mag.size());
  for (const TriadSample& s : recording.mag) {
    if (s.t_ns >= start_ns && s.t_ns <= end_ns) points.emplace_back(s.v.x(), s.v.y());
  }
  out.points = points.size();
  if (points.empty()) {
    out.reason = "no magnetometer samples in the motion phase";
    return out;
  }
  const est::CircleFit fit = est::fit_circle_taubin(points);
  if (fit.status != est::CircleFitStatus::kOk) {
    out.reason = "circle fit failed on the motion phase";
    return out;
  }
  out.offset_uT = Vec3(fit.centre.x(), fit.centre.y(), 0.0);
  out.radius_uT = fit.radius;
  out.rms_residual_uT = fit.rms_residual;
  out.applied = true;
  return out;
}

void remove_hard_iron(ImuRecording& recording, const HardIronEstimate& estimate) {
  if (!estimate.applied) return;
  for (TriadSample& s : recording.mag) s.v -= estimate.offset_uT;
}

}  // namespace imurig::analysis
