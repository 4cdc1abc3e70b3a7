#include "estimators/replay.hpp"

#include <cmath>
#include <limits>
#include <stdexcept>
#include <string>

#include "estimators/initialisation.hpp"
#include "estimators/quaternion.hpp"

namespace imurig::est {

ReplayCursor::ReplayCursor(const ImuRecording& recording, AttitudeEstimator& estimator,
                           const ReplayOptions& options)
    : recording_(recording), estimator_(estimator), options_(options) {}

void ReplayCursor::collect_flags() noexcept {
  if (options_.record_flags) flags_ |= estimator_.diagnostics().last_flags;
}

void ReplayCursor::advance_to(std::int64_t t_ns) noexcept {
  if (have_time_ && t_ns <= state_t_ns_) return;  // same time (or out of order): apply in place
  if (have_time_ && have_gyr_) {
    // t_ns > state_t_ns_, so the unsigned difference is the exact positive step even where the
    // signed subtraction of two extreme timestamps would overflow.
    const std::uint64_t step_ns =
        static_cast<std::uint64_t>(t_ns) - static_cast<std::uint64_t>(state_t_ns_);
    const double step_s = static_cast<double>(step_ns) * 1e-9;
    if (step_s > options_.max_gap_s) {
      ++stats_.gaps;
      stats_.diagnostics.raise(kFlagGap);
      flags_ |= options_.record_flags ? kFlagGap : 0u;
      reinit_pending_ = true;
    } else {
      estimator_.update_gyr(held_gyr_, step_s);
      collect_flags();
    }
  }
  state_t_ns_ = t_ns;
  have_time_ = true;
}

void ReplayCursor::reject(std::uint64_t& counter) noexcept {
  ++counter;
  stats_.diagnostics.raise(kFlagImplausible);
  if (options_.record_flags) flags_ |= kFlagImplausible;
}

namespace replay_detail {

void add_counts(Diagnostics& into, const Diagnostics& d) noexcept {
  into.gyr_samples += d.gyr_samples;
  into.acc_samples += d.acc_samples;
  into.mag_samples += d.mag_samples;
  into.rejected_gyr += d.rejected_gyr;
  into.rejected_acc += d.rejected_acc;
  into.rejected_mag += d.rejected_mag;
  into.saturated_gyr += d.saturated_gyr;
  into.sticky_flags |= d.sticky_flags;
}

}  // namespace replay_detail

void ReplayCursor::reinitialise(const Vec3& acc) noexcept {
  // Tilt from this sample, heading and bias from before the gap (replay.hpp).
  const Vec3 tilt = euler_zyx(tilt_from_accelerometer(acc));
  const double yaw = euler_zyx(estimator_.attitude()).x();
  const Vec3 bias = estimator_.gyro_bias();
  replay_detail::add_counts(stats_.diagnostics, estimator_.diagnostics());
  estimator_.reset(from_euler_zyx(yaw, tilt.y(), tilt.z()), bias);
  ++stats_.reinitialisations;
  stats_.diagnostics.raise(kFlagReinitialised);
  if (options_.record_flags) flags_ |= kFlagReinitialised;
  reinit_pending_ = false;
}

void ReplayCursor::apply_acc(const Vec3& acc) noexcept {
  if (!plausible_acc(acc)) return reject(stats_.implausible_acc);
  if (reinit_pending_ && acc.norm() > 1e-6) reinitialise(acc);
  estimator_.update_acc(acc);
  collect_flags();
}

void ReplayCursor::apply_mag(const Vec3& mag) noexcept {
  if (!plausible_mag(mag)) return reject(stats_.implausible_mag);
  estimator_.update_mag(mag);
  collect_flags();
}

ReplayStatistics ReplayCursor::statistics() const noexcept {
  ReplayStatistics out = stats_;
  replay_detail::add_counts(out.diagnostics, estimator_.diagnostics());
  out.diagnostics.last_flags = estimator_.diagnostics().last_flags;
  out.diagnostics.rejected_gyr += out.implausible_gyr;
  out.diagnostics.rejected_acc += out.implausible_acc;
  out.diagnostics.rejected_mag += out.implausible_mag;
  return out;
}

ReplayCursor::Stream ReplayCursor::next_stream() const noexcept {
  // The next accelerometer or magnetometer event strictly before the pending gyro sample; at equal
  // timestamps the accelerometer goes first.
  const std::int64_t t_gyr = recording_.gyr[gyr_index_].t_ns;
  const bool acc_left = acc_index_ < recording_.acc.size();
  const bool mag_left = mag_index_ < recording_.mag.size();
  const bool acc_due = acc_left && recording_.acc[acc_index_].t_ns < t_gyr;
  const bool mag_due = mag_left && recording_.mag[mag_index_].t_ns < t_gyr;
  if (acc_due && mag_due) {
    return recording_.acc[acc_index_].t_ns <= recording_.mag[mag_index_].t_ns ? Stream::kAcc
                                                                              : Stream::kMag;
  }
  if (acc_due) return Stream::kAcc;
  if (mag_due) return Stream::kMag;
  return Stream::kNone;
}

bool ReplayCursor::next(EstimateSample& out) noexcept {
  if (gyr_index_ >= recording_.gyr.size()) return false;

  // 1. Accelerometer and magnetometer events before the pending gyro sample, in time order.
  for (Stream s = next_stream(); s != Stream::kNone; s = next_stream()) {
    if (s == Stream::kAcc) {
      const TriadSample& sample = recording_.acc[acc_index_++];
      advance_to(sample.t_ns);
      apply_acc(sample.v);
    } else {
      const TriadSample& sample = recording_.mag[mag_index_++];
      advance_to(sample.t_ns);
      apply_mag(sample.v);
    }
  }

  // 2. The gyro sample: propagate up to it with the previous rate, then hold the new one (an
  //    implausible one is not held: the previous rate stays).
  //    With kIntervalEndingAtSample a plausible sample is held first, so it covers the step that
  //    ends at its own timestamp.
  const TriadSample& gyr = recording_.gyr[gyr_index_++];
  const bool plausible = plausible_gyr(gyr.v);
  if (plausible && have_gyr_ && options_.gyro_timing == GyroTiming::kIntervalEndingAtSample) {
    held_gyr_ = gyr.v;
  }
  advance_to(gyr.t_ns);
  if (plausible) {
    held_gyr_ = gyr.v;
    have_gyr_ = true;
  } else {
    reject(stats_.implausible_gyr);
  }

  // 3. Events at the same timestamp, accelerometer before magnetometer, so the output is taken
  //    "after all events at that time".
  while (acc_index_ < recording_.acc.size() && recording_.acc[acc_index_].t_ns == gyr.t_ns) {
    apply_acc(recording_.acc[acc_index_++].v);
  }
  while (mag_index_ < recording_.mag.size() && recording_.mag[mag_index_].t_ns == gyr.t_ns) {
    apply_mag(recording_.mag[mag_index_++].v);
  }

  out.t_ns = gyr.t_ns;
  out.q_wb = estimator_.attitude();
  out.gyro_bias = estimator_.gyro_bias();
  out.flags = flags_;
  flags_ = 0;
  return true;
}

std::vector<EstimateSample> replay(const ImuRecording& recording, AttitudeEstimator& estimator,
                                   const ReplayOptions& options, ReplayStatistics* statistics) {
  std::vector<EstimateSample> out;
  out.reserve(recording.gyr.size());
  ReplayCursor cursor(recording, estimator, options);
  EstimateSample sample;
  while (cursor.next(sample)) out.push_back(sample);
  if (statistics != nullptr) *statistics = cursor.statistics();
  return out;
}

namespace {

std::int64_t saturating_add(std::int64_t a, std::int64_t b) {
  if (b > 0 && a > std::numeric_limits<std::int64_t>::max() - b) {
    return std::numeric_limits<std::int64_t>::max();
  }
  if (b < 0 && a < std::numeric_limits<std::int64_t>::min() - b) {
    return std::numeric_limits<std::int64_t>::min();
  }
  return a + b;
}

// Centred moving average of |ω − bias| over kMotionSmoothingS, compared with the threshold.
std::vector<bool> moving_mask(const std::vector<TriadSample>& gyr, const Vec3& bias,
                              double threshold) {
  // Implausible samples (plausibility.hpp) add neither to the sum nor to the count, so one
  // spike cannot mark its neighbourhood as motion nor poison the sums after it.
  const std::size_t n = gyr.size();
  std::vector<double> prefix(n + 1, 0.0);
  std::vector<std::size_t> counted(n + 1, 0);
  for (std::size_t k = 0; k < n; ++k) {
    const bool use = plausible_gyr(gyr[k].v);
    prefix[k + 1] = prefix[k] + (use ? (gyr[k].v - bias).norm() : 0.0);
    counted[k + 1] = counted[k] + (use ? 1 : 0);
  }
  const std::int64_t half_ns = s_to_ns(0.5 * kMotionSmoothingS);
  std::vector<bool> moving(n, false);
  std::size_t lo = 0;
  std::size_t hi = 0;
  for (std::size_t k = 0; k < n; ++k) {
    const std::int64_t t_lo = saturating_add(gyr[k].t_ns, -half_ns);
    const std::int64_t t_hi = saturating_add(gyr[k].t_ns, half_ns);
    while (lo < k && gyr[lo].t_ns < t_lo) ++lo;
    if (lo > k) lo = k;
    if (hi < k + 1) hi = k + 1;
    while (hi < n && gyr[hi].t_ns <= t_hi) ++hi;
    const std::size_t count = counted[hi] - counted[lo];
    const double mean = count > 0 ? (prefix[hi] - prefix[lo]) / static_cast<double>(count) : 0.0;
    moving[k] = mean > threshold;
  }
  return moving;
}

void check_motion_arguments(double rate_threshold_rad_s, double min_duration_s) {
  if (!std::isfinite(rate_threshold_rad_s) || rate_threshold_rad_s <= 0.0) {
    throw std::invalid_argument(
        "detect_motion: rate_threshold_rad_s must be positive and finite, got " +
        std::to_string(rate_threshold_rad_s));
  }
  if (!std::isfinite(min_duration_s) || min_duration_s < 0.0) {
    throw std::invalid_argument(
        "detect_motion: min_duration_s must be non-negative and finite, got " +
        std::to_string(min_duration_s));
  }
}

}  // namespace

std::vector<MotionInterval> detect_motion(const ImuRecording& recording,
                                          const Vec3& rest_bias_rad_s, double rate_threshold_rad_s,
                                          double min_duration_s) {
  check_motion_arguments(rate_threshold_rad_s, min_duration_s);
  const std::vector<TriadSample>& gyr = recording.gyr;
  const std::vector<bool> moving = moving_mask(gyr, rest_bias_rad_s, rate_threshold_rad_s);

  std::vector<MotionInterval> runs;
  for (std::size_t k = 0; k < gyr.size(); ++k) {
    if (!moving[k]) continue;
    if (k > 0 && moving[k - 1]) {
      runs.back().end_ns = gyr[k].t_ns;
    } else {
      runs.push_back({gyr[k].t_ns, gyr[k].t_ns});
    }
  }

  const double min_ns = min_duration_s * 1e9;
  std::vector<MotionInterval> bridged;
  for (const MotionInterval& run : runs) {
    if (!bridged.empty() &&
        static_cast<double>(run.start_ns) - static_cast<double>(bridged.back().end_ns) < min_ns) {
      bridged.back().end_ns = run.end_ns;
    } else {
      bridged.push_back(run);
    }
  }

  std::vector<MotionInterval> out;
  for (const MotionInterval& interval : bridged) {
    if (static_cast<double>(interval.end_ns) - static_cast<double>(interval.start_ns) >= min_ns) {
      out.push_back(interval);
    }
  }
  return out;
}

std::vector<MotionInterval> detect_motion(const ImuRecording& recording,
                                          double rate_threshold_rad_s, double min_duration_s) {
  check_motion_arguments(rate_threshold_rad_s, min_duration_s);
  const std::vector<bool> moving = moving_mask(recording.gyr, Vec3::Zero(), rate_threshold_rad_s);
  Vec3 sum = Vec3::Zero();
  std::size_t count = 0;
  for (std::size_t k = 0; k < recording.gyr.size(); ++k) {
    if (moving[k] || !plausible_gyr(recording.gyr[k].v)) continue;
    sum += recording.gyr[k].v;
    ++count;
  }
  const Vec3 bias = count > 0 ? Vec3(sum / static_cast<double>(count)) : Vec3::Zero();
  return detect_motion(recording, bias, rate_threshold_rad_s, min_duration_s);
}

}  // namespace imurig::est
