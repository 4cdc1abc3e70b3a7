#include "estimators/initialisation.hpp"

#include <algorithm>
#include <cmath>
#include <span>
#include <stdexcept>
#include <string>

#include "estimators/plausibility.hpp"
#include "estimators/qmethod.hpp"
#include "estimators/quaternion.hpp"
#include "estimators/sensor_noise.hpp"

namespace imurig::est {

namespace {

void check_window(double window_s, const char* function) {
  if (!std::isfinite(window_s) || window_s <= 0.0) {
    throw std::invalid_argument(std::string(function) +
                                ": window_s must be positive and finite, got " +
                                std::to_string(window_s));
  }
}

std::string window_text(double window_s) {
  std::string text = std::to_string(window_s);
  text.erase(text.find_last_not_of('0') + 1);
  if (!text.empty() && text.back() == '.') text.pop_back();
  return "the first " + text + " s";
}

// The samples of one sensor in [t_first, t_first + window_s) on its own clock; throws when there
// are fewer than `min_samples`.
std::span<const TriadSample> rest_window(const std::vector<TriadSample>& samples, double window_s,
                                         std::size_t min_samples, const char* function,
                                         const char* sensor) {
  std::size_t n = 0;
  if (!samples.empty()) {
    const double end_s = ns_to_s(samples.front().t_ns) + window_s;
    while (n < samples.size() && ns_to_s(samples[n].t_ns) < end_s) ++n;
  }
  if (n < min_samples) {
    throw std::runtime_error(std::string(function) + ": " + std::to_string(n) + " " + sensor +
                             " samples in " + window_text(window_s) + ", need at least " +
                             std::to_string(min_samples));
  }
  return {samples.data(), n};
}

// Mean of the plausible samples (plausibility.hpp): one spike of 1e200 in a rest window must not
// become the bias or the gravity direction. Throws when none is plausible.
template <typename Plausible>
Vec3 plausible_mean(std::span<const TriadSample> samples, Plausible plausible, const char* function,
                    const char* sensor) {
  Vec3 sum = Vec3::Zero();
  std::size_t n = 0;
  for (const TriadSample& s : samples) {
    if (!plausible(s.v)) continue;
    sum += s.v;
    ++n;
  }
  if (n == 0) {
    throw std::runtime_error(std::string(function) + ": none of the " +
                             std::to_string(samples.size()) + " " + sensor +
                             " samples in the rest window is plausible (non-finite, or beyond "
                             "any MEMS sensor's range)");
  }
  return sum / static_cast<double>(n);
}

Vec3 mean_gyr(std::span<const TriadSample> samples, const char* function) {
  return plausible_mean(samples, plausible_gyr, function, "gyro");
}
Vec3 mean_acc(std::span<const TriadSample> samples, const char* function) {
  return plausible_mean(samples, plausible_acc, function, "accelerometer");
}
Vec3 mean_mag(std::span<const TriadSample> samples, const char* function) {
  return plausible_mean(samples, plausible_mag, function, "magnetometer");
}

// Largest per-axis sample standard deviation (n − 1) of the vectors f(sample).
template <typename F>
double largest_axis_std(std::span<const TriadSample> samples, F f) {
  Vec3 sum = Vec3::Zero();
  for (const TriadSample& s : samples) sum += f(s.v);
  const Vec3 m = sum / static_cast<double>(samples.size());
  Vec3 sq = Vec3::Zero();
  for (const TriadSample& s : samples) sq += (f(s.v) - m).cwiseAbs2();
  return std::sqrt(sq.maxCoeff() / static_cast<double>(samples.size() - 1));
}

Vec3 checked_direction(const Vec3& v, const char* function, const char* what) {
  const double norm = v.norm();
  if (!std::isfinite(norm) || norm < 1e-9) {
    throw std::runtime_error(std::string(function) + ": the " + what +
                             " has zero or non-finite norm");
  }
  return v / norm;
}

std::string describe(QMethodStatus status) {
  switch (status) {
    case QMethodStatus::kOk:
      return "ok";
    case QMethodStatus::kTooFewVectors:
      return "fewer than two observations with positive weight";
    case QMethodStatus::kNonFinite:
      return "non-finite vector or weight";
    case QMethodStatus::kZeroVector:
      return "a zero vector";
    case QMethodStatus::kNegativeWeight:
      return "a negative weight";
    case QMethodStatus::kParallelVectors:
      return "the mean accelerometer and magnetometer (or gravity and B0) are parallel";
  }
  return "unknown status";
}

}  // namespace

Quat tilt_from_accelerometer(const Vec3& acc_body) {
  // At rest â = −Rᵀe3 = [sin θ, −sin φ cos θ, −cos φ cos θ] for q_wb = Rz(ψ)Ry(θ)Rx(φ).
  const double pitch = std::atan2(acc_body.x(), std::hypot(acc_body.y(), acc_body.z()));
  const double roll = std::atan2(-acc_body.y(), -acc_body.z());
  return from_euler_zyx(0.0, pitch, roll);
}

QMethodWeights q_method_weights(const ImuRecording& recording, double window_s) {
  constexpr const char* kFn = "q_method_weights";
  check_window(window_s, kFn);
  const std::span<const TriadSample> acc =
      rest_window(recording.acc, window_s, 2, kFn, "accelerometer");
  QMethodWeights w;
  const Vec3 acc_mean = mean_acc(acc, kFn);
  const double g = acc_mean.norm();
  checked_direction(acc_mean, kFn, "mean accelerometer");
  for (const TriadSample& s : acc) {
    if (!(s.v.norm() > 0.0)) {
      throw std::runtime_error(std::string(kFn) + ": an accelerometer sample at " +
                               std::to_string(s.t_ns) + " ns has zero norm");
    }
  }
  const double acc_floor = kAccLsbMps2 / std::sqrt(12.0) / g;
  w.acc_sigma = std::max(
      largest_axis_std(acc, [](const Vec3& v) -> Vec3 { return v.normalized(); }), acc_floor);
  w.acc = 1.0 / (w.acc_sigma * w.acc_sigma);

  if (recording.has_magnetometer()) {
    const std::span<const TriadSample> mag =
        rest_window(recording.mag, window_s, 2, kFn, "magnetometer");
    const Vec3 mag_mean = mean_mag(mag, kFn);
    const double field = mag_mean.norm();
    checked_direction(mag_mean, kFn, "mean magnetometer field");
    const double mag_floor = kMagLsbUt / std::sqrt(12.0) / field;
    w.mag_sigma =
        std::max(largest_axis_std(mag, [](const Vec3& v) -> Vec3 { return v; }) / field, mag_floor);
    w.mag = 1.0 / (w.mag_sigma * w.mag_sigma);
  }
  return w;
}

Vec3 reference_field_from_rest(const ImuRecording& recording, double window_s) {
  constexpr const char* kFn = "reference_field_from_rest";
  check_window(window_s, kFn);
  const Vec3 acc_mean =
      mean_acc(rest_window(recording.acc, window_s, 1, kFn, "accelerometer"), kFn);
  const Vec3 mag_mean = mean_mag(rest_window(recording.mag, window_s, 1, kFn, "magnetometer"), kFn);
  checked_direction(acc_mean, kFn, "mean accelerometer");
  checked_direction(mag_mean, kFn, "mean magnetometer field");
  // Level the mean field (body → yaw-0 NED); its horizontal part then defines magnetic north.
  const Vec3 levelled = tilt_from_accelerometer(acc_mean) * mag_mean;
  const double horizontal = std::hypot(levelled.x(), levelled.y());
  if (horizontal < 1e-3 * levelled.norm()) {
    throw std::runtime_error(std::string(kFn) +
                             ": the horizontal field is ~0 (field parallel to gravity): "
                             "magnetic north is undefined");
  }
  return {horizontal, 0.0, levelled.z()};
}

InitialState initial_state(const ImuRecording& recording, InitMode mode, const Vec3& b0_world_uT,
                           double window_s) {
  constexpr const char* kFn = "initial_state";
  check_window(window_s, kFn);
  InitialState state;
  state.mode = mode;
  const std::span<const TriadSample> gyr = rest_window(recording.gyr, window_s, 1, kFn, "gyro");
  state.gyr_samples = gyr.size();
  state.gyro_bias_rad_s = mean_gyr(gyr, kFn);  // the paper: mean over the first 60 s of rest
  if (mode == InitMode::kPaper) return state;

  const std::span<const TriadSample> acc =
      rest_window(recording.acc, window_s, 1, kFn, "accelerometer");
  state.acc_samples = acc.size();
  const Vec3 acc_mean = mean_acc(acc, kFn);
  checked_direction(acc_mean, kFn, "mean accelerometer");

  if (!recording.has_magnetometer()) {
    state.q_wb = tilt_from_accelerometer(acc_mean);
    state.heading = InitHeading::kYawZero;
    return state;
  }

  const Vec3 b0_direction = checked_direction(b0_world_uT, kFn, "reference field b0_world_uT");
  const std::span<const TriadSample> mag =
      rest_window(recording.mag, window_s, 1, kFn, "magnetometer");
  state.mag_samples = mag.size();
  const Vec3 mag_mean = mean_mag(mag, kFn);
  checked_direction(mag_mean, kFn, "mean magnetometer field");

  const QMethodWeights weights = q_method_weights(recording, window_s);
  // Wahba: b_i = R_bw r_i with r_acc = −e3 (â = −Rᵀe3 at rest) and r_mag = B0/‖B0‖.
  const VectorObservation observations[2] = {
      {acc_mean, -Vec3::UnitZ(), weights.acc},
      {mag_mean, b0_direction, weights.mag},
  };
  const QMethodResult result = davenport_q_method(observations);
  if (result.status != QMethodStatus::kOk) {
    throw std::runtime_error(std::string(kFn) +
                             ": q-method failed on the rest window: " + describe(result.status));
  }
  state.q_wb = result.q_wb;
  state.q_method_loss = result.loss;
  state.heading = InitHeading::kMagnetometer;
  return state;
}

}  // namespace imurig::est
