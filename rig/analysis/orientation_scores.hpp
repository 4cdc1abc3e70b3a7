// Orientation error of an estimate against a truth with BROAD's metric (D. Laidig, M. Caruso,
// A. Cereatti, T. Seel, "BROAD — A Benchmark for Robust Inertial Orientation Estimation", Data
// 6(7):72, 2021): with e = q_est ⊗ q_true⁻¹ (the error in the world frame), normalised to w ≥ 0,
//   total       = 2·acos(e_w)
//   heading     = 2·atan(|e_z / e_w|)
//   inclination = 2·acos(√(e_w² + e_z²))
// each an RMS in degrees over the scored samples. Samples are matched by nearest timestamp within
// a tolerance; a truth sample with a non-finite quaternion (occluded markers) is skipped. BROAD
// scores the samples with moving = 1 only and removes no heading offset; both are options here.
#pragma once

#include <cstddef>
#include <filesystem>
#include <span>
#include <string>
#include <vector>

#include "estimators/types.hpp"

namespace imurig::analysis {

/// One orientation sample: q_wb (body → world), and for a truth BROAD's movement mask.
struct TimedAttitude {
  double t_s = 0.0;
  Quat q = Quat::Identity();
  bool moving = true;  // a truth without a moving column: every sample counts as moving
};

/// `t_s,qw,qx,qy,qz[,…]` as `rig estimate` writes it, or a truth `t_s,qw,qx,qy,qz[,moving]`: the
/// header names the columns (t_s, qw, qx, qy, qz required, moving optional, others ignored).
/// Quaternion fields may be nan (truth with occlusions); times must increase strictly. Throws
/// std::runtime_error naming file and line.
struct AttitudeSeries {
  std::vector<TimedAttitude> samples;
  bool has_moving = false;
};
AttitudeSeries read_attitude_csv(const std::filesystem::path& path);

struct ScoreOptions {
  double tolerance_s = 0.001;          // nearest estimate within this of the truth time, s
  bool moving_only = true;             // BROAD: the samples with moving = 1
  bool remove_heading_offset = false;  // subtract the circular mean heading error first
};

struct OrientationScores {
  double total_deg = 0.0;
  double heading_deg = 0.0;
  double inclination_deg = 0.0;
  double heading_offset_deg = 0.0;  // removed (0 unless remove_heading_offset)
  std::size_t scored = 0;           // truth samples matched and scored
  std::size_t unmatched = 0;        // selected truth samples without an estimate in tolerance
};

/// The error split of one error quaternion e = q_est ⊗ q_true⁻¹, radians.
struct ErrorAngles {
  double total = 0.0;
  double heading = 0.0;
  double inclination = 0.0;
};
ErrorAngles error_angles(const Quat& q_est, const Quat& q_true);

/// Scores `estimate` against `truth` (both sorted by time). Throws std::runtime_error when no
/// truth sample can be scored.
OrientationScores score_orientation(std::span<const TimedAttitude> estimate,
                                    std::span<const TimedAttitude> truth,
                                    const ScoreOptions& options = {});

}  // namespace imurig::analysis
