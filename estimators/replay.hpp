// Replay driver: runs one AttitudeEstimator over an ImuRecording in event-time order and records
// one estimate per gyro sample. The same driver serves every estimator, so differences between
// filters come from the filters, not from how samples were fed to them.
//
// Semantics (exact, so that results are reproducible and comparable):
// - Each sensor keeps its own clock: the three streams are merged by timestamp, never resampled.
//   At equal timestamps the order is gyro, then accelerometer, then magnetometer (stable).
// - The driver keeps a state time t_s. For each event at time t: if a gyro sample has been seen
//   and t > t_s, the state is propagated with the latest gyro sample held constant (zero-order
//   hold): est.update_gyr(ω_held, (t − t_s)·1e-9), then t_s = t. Then the event is applied:
//   gyro → ω_held = value; accelerometer → est.update_acc; magnetometer → est.update_mag.
//   So an accelerometer or magnetometer sample between two gyro samples is applied exactly at its
//   own time (the gyro propagation is sub-stepped up to it).
// - Before the first gyro sample there is no rate to propagate with: accelerometer and
//   magnetometer events are applied at their times without propagation.
// - One EstimateSample is produced per gyro sample, at the gyro's timestamp, after every event
//   with that timestamp has been applied. Events after the last gyro sample are not applied
//   (no output would reflect them). A recording without gyro samples gives no output.
// - The driver never calls est.reset(): the caller sets the initial attitude and bias
//   (initialisation.hpp) before replaying.
// - Implausible samples (plausibility.hpp: non-finite, or beyond any MEMS sensor) never reach
//   the estimator: an implausible gyro sample is not held (the previous rate stays held, its
//   output is still produced), an implausible accelerometer or magnetometer sample is skipped.
//   Each is counted in ReplayStatistics and flagged kFlagImplausible.
// - A step longer than ReplayOptions::max_gap_s (default kMaxGapS) is a gap: it is not
//   propagated (a rate held that long is no data), and at the first plausible accelerometer
//   sample after it the estimator is re-initialised: reset() with the tilt of that sample, the
//   heading of the attitude before the gap and the bias before the gap (the heading is then
//   corrected by the magnetometer as at start-up). Counted and flagged kFlagGap and
//   kFlagReinitialised. Shorter steps are one update_gyr step with the held rate.
#pragma once

#include <cstddef>
#include <cstdint>
#include <vector>

#include "estimators/diagnostics.hpp"
#include "estimators/estimator.hpp"
#include "estimators/plausibility.hpp"
#include "estimators/recording.hpp"
#include "estimators/types.hpp"

namespace imurig::est {

/// The estimator's output at one gyro sample time.
struct EstimateSample {
  std::int64_t t_ns = 0;
  Quat q_wb = Quat::Identity();   // body → NED world
  Vec3 gyro_bias = Vec3::Zero();  // rad/s, sensor frame
  std::uint32_t flags = 0;        // OR of Diagnostics::last_flags since the previous output
};

/// What a gyro sample stands for (the file comment's zero-order hold is kHoldFromSample).
enum class GyroTiming {
  /// The sample's rate holds from its timestamp until the next gyro sample (an instantaneous
  /// sample, as the simulated BNO055 takes it).
  kHoldFromSample,
  /// The sample is the rate over the interval that ends at its timestamp, as an IMU that
  /// integrates or low-passes its output reports it (VQF's convention, Laidig & Seel 2023): the
  /// state is propagated up to the sample's time with the sample itself. An accelerometer or
  /// magnetometer event between two gyro samples is reached with the latest rate held, and the
  /// new sample covers the rest of its interval. Causal: no sample is used before its timestamp.
  kIntervalEndingAtSample,
};

struct ReplayOptions {
  /// Record the estimator's diagnostic flags (OR of last_flags after every update call since the
  /// previous output). When false, every EstimateSample::flags is 0.
  bool record_flags = true;
  /// Steps longer than this (s) are gaps: not propagated, re-initialised after (file comment).
  double max_gap_s = kMaxGapS;
  GyroTiming gyro_timing = GyroTiming::kHoldFromSample;
};

/// What the driver did besides feeding samples, and the estimator's diagnostics summed over
/// every re-initialisation (reset() clears the estimator's own) plus the driver's rejections.
struct ReplayStatistics {
  std::uint64_t implausible_gyr = 0;
  std::uint64_t implausible_acc = 0;
  std::uint64_t implausible_mag = 0;
  std::uint64_t gaps = 0;               // steps longer than max_gap_s
  std::uint64_t reinitialisations = 0;  // resets after a gap
  Diagnostics diagnostics;
};

/// Streaming form of replay(): yields one EstimateSample per gyro sample, in order. Holds
/// references to the recording and the estimator, which must outlive the cursor. Allocation-free.
class ReplayCursor {
 public:
  ReplayCursor(const ImuRecording& recording, AttitudeEstimator& estimator,
               const ReplayOptions& options = {});

  /// Advances to the next gyro sample time and writes the estimate there. Returns false (and
  /// leaves `out` untouched) when the recording has no more gyro samples.
  bool next(EstimateSample& out) noexcept;

  /// Gyro samples already emitted.
  std::size_t emitted() const noexcept { return gyr_index_; }

  /// The statistics so far (diagnostics include the estimator's current ones).
  ReplayStatistics statistics() const noexcept;

 private:
  enum class Stream { kGyr, kAcc, kMag, kNone };

  Stream next_stream() const noexcept;
  void advance_to(std::int64_t t_ns) noexcept;
  void collect_flags() noexcept;
  void apply_acc(const Vec3& acc) noexcept;
  void apply_mag(const Vec3& mag) noexcept;
  void reinitialise(const Vec3& acc) noexcept;
  void reject(std::uint64_t& counter) noexcept;

  const ImuRecording& recording_;
  AttitudeEstimator& estimator_;
  ReplayOptions options_;
  std::size_t gyr_index_ = 0;
  std::size_t acc_index_ = 0;
  std::size_t mag_index_ = 0;
  bool have_gyr_ = false;
  bool have_time_ = false;
  std::int64_t state_t_ns_ = 0;
  Vec3 held_gyr_ = Vec3::Zero();
  std::uint32_t flags_ = 0;
  bool reinit_pending_ = false;
  ReplayStatistics stats_;  // diagnostics: the estimator's before the last reset plus rejections
};

/// Replays the whole recording (see the file comment). The output is reserved once
/// (recording.gyr.size() samples); nothing else is allocated.
std::vector<EstimateSample> replay(const ImuRecording& recording, AttitudeEstimator& estimator,
                                   const ReplayOptions& options = {},
                                   ReplayStatistics* statistics = nullptr);

/// A motion interval [start_ns, end_ns] on the gyro clock: start is the first and end the last
/// gyro sample classified as moving.
struct MotionInterval {
  std::int64_t start_ns = 0;
  std::int64_t end_ns = 0;
};

/// Smoothing window of detect_motion: a centred moving average of |ω − bias| over this span,
/// long enough to average out the gyro's white noise (0.05 °/s per sample at 100 Hz), short
/// enough to resolve a 180 °/s² table ramp within a few degrees per second.
inline constexpr double kMotionSmoothingS = 0.2;

/// Motion intervals from the gyro alone, for recordings without truth. A sample is moving when
/// the centred kMotionSmoothingS moving average of |ω − rest_bias| exceeds rate_threshold_rad_s.
/// Rest gaps shorter than min_duration_s inside motion are bridged (a table reversing direction
/// passes through zero rate), then intervals shorter than min_duration_s are dropped.
/// Throws std::invalid_argument for a non-positive or non-finite threshold or negative duration.
std::vector<MotionInterval> detect_motion(const ImuRecording& recording,
                                          const Vec3& rest_bias_rad_s, double rate_threshold_rad_s,
                                          double min_duration_s);

/// As above with the rest bias estimated from the recording: first the samples at rest are taken
/// with bias 0 (valid while the gyro bias is well below the threshold, as for the BNO055's
/// < 1 °/s against turntable rates of 18 °/s and up), then their mean is the rest bias and the
/// classification is repeated with it.
std::vector<MotionInterval> detect_motion(const ImuRecording& recording,
                                          double rate_threshold_rad_s, double min_duration_s);

}  // namespace imurig::est
