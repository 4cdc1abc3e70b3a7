// The truth of a run on the rig, reconstructed as docs/campaign.md ("Truth on the rig") describes,
// from what the host logged (rig/campaign/run_capture.hpp) and the recording itself:
//
//  1. Clock: host instants map to module ticks through the offset and rate fitted from the
//     time-sync exchanges before, during and after the record.
//  2. Table angle: each move follows the commanded profile (rig/analysis/table_motion_model.hpp);
//     its start (and, for a velocity move, its stop) instant is fitted to the position read-backs,
//     each stamped at the midpoint of its request and reply. Between read-backs the truth is the
//     profile.
//  3. Gyro refinement: the rate about the table axis the gyro saw is matched against the profile's
//     rate over the ramps, which fixes what the host's timestamps cannot (latency asymmetry,
//     jitter): one time shift for the run, plus the gyro's scale about the axis as a by-product.
//  4. Mounting and heading, once, from the rest phase before the motion and independently of any
//     estimator: the table axis in the sensor frame from the gyro during the motion (it is the
//     world's vertical on a levelled table), the heading from the magnetometer at rest against the
//     reference field (known, or B0 = [|B_h|, 0, B_v] estimated there: magnetic north).
//  5. Check: a read-back that departs from the fitted profile by more than 0.05° beyond what its
//     timing uncertainty explains (rate × half its round trip) flags the run (stall, missed steps).
//
// The result is the metrics' truth: one sample per gyro sample, at the gyro's timestamp.
#pragma once

#include <optional>
#include <string>
#include <vector>

#include <nlohmann/json.hpp>

#include "estimators/metrics.hpp"
#include "estimators/recording.hpp"
#include "rig/analysis/table_motion_model.hpp"
#include "rig/campaign/run_capture.hpp"

namespace imurig::analysis {

struct TruthOptions {
  std::optional<Vec3> b0_world_uT;         // the reference field in NED; unset: from the rest phase
  Vec3 mag_hard_iron_uT = Vec3::Zero();    // subtracted from the magnetometer before the heading
  Mat3 mag_correction = Mat3::Identity();  // then applied (in-plane soft iron, hard_iron.hpp)
  double deviation_threshold_deg = 0.05;   // docs/campaign.md, "Truth on the rig"
  bool refine_with_gyro = true;
  double max_gyro_shift_s = 0.05;  // a larger shift is not applied: flagged instead
  double rest_margin_s = 0.5;      // samples this close to a move do not count as rest
};

/// The gyro's time shift measured on one ramp of the table (module seconds).
struct RampShift {
  double t_s = 0.0;      // middle of the ramp
  double shift_s = 0.0;  // truth(t) = table(t + shift)
};

struct ReconstructedTruth {
  std::vector<est::TruthSample> series;  // one per gyro sample of the recording
  std::vector<std::string> flags;        // empty: nothing flagged
  double max_deviation_deg = 0.0;        // worst read-back departure beyond its timing uncertainty

  TableMotionModel table;  // fitted, module seconds
  rig::module::ClockFit clock;
  double gyro_time_shift_s = 0.0;      // the run's: truth(t) = table(t + shift)
  std::vector<RampShift> ramp_shifts;  // per ramp, in time order; interpolated between ramps
  /// The shift applied at module time t: linear between ramps, constant beyond the first and
  /// last, the run's when no ramp was measured.
  double shift_at(double t_s) const;
  double gyro_axis_scale = 1.0;      // gyro rate about the axis / table rate (ramps and cruise)
  Vec3 axis_b = Vec3::UnitZ();       // table axis (world down on a levelled table), sensor frame
  double axis_vs_gravity_deg = 0.0;  // angle between axis_b and the gravity seen at rest
  Vec3 gyro_bias_rest_rad_s = Vec3::Zero();
  Quat q_rest = Quat::Identity();   // attitude at the initial rest
  Vec3 b0_world_uT = Vec3::Zero();  // the field the heading refers to
  bool b0_estimated = false;
  std::size_t readbacks_used = 0;
  double readback_residual_rms_deg = 0.0;
  std::size_t rest_samples = 0;

  /// Everything above but the series, for the truth row's summary column.
  nlohmann::json summary() const;
};

/// Throws std::invalid_argument when the inputs cannot give a truth at all (no gyro samples, no
/// read-back, no time sync), naming what is missing. A run that went wrong still gets a truth,
/// with its flags.
ReconstructedTruth reconstruct_truth(const campaign::RunCapture& capture, const ImuRecording& imu,
                                     const TruthOptions& options = {});

}  // namespace imurig::analysis
