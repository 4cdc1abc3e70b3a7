#include "estimators/stillness.hpp"

#include <algorithm>
#include <cmath>
#include <optional>
#include <stdexcept>
#include <string>

namespace imurig::est {
namespace {

// Running sums for a window's mean and per-axis std, shifted by the window's first sample so the
// sum of squares does not cancel catastrophically for a large mean.
struct Moments {
  Vec3 shift = Vec3::Zero();
  Vec3 sum = Vec3::Zero();
  Vec3 sum_sq = Vec3::Zero();
  std::size_t n = 0;

  void add(const Vec3& v) {
    if (n == 0) shift = v;
    const Vec3 d = v - shift;
    sum += d;
    sum_sq += d.cwiseProduct(d);
    ++n;
  }
  Vec3 mean() const { return shift + sum / static_cast<double>(n); }
  double max_std() const {
    if (n < 2) return 0.0;
    const double nn = static_cast<double>(n);
    const Vec3 var = (sum_sq - sum.cwiseProduct(sum) / nn) / (nn - 1.0);
    return var.cwiseMax(0.0).cwiseSqrt().maxCoeff();
  }
};

void check_param(double value, const char* name) {
  if (!std::isfinite(value) || !(value > 0.0)) {
    throw std::invalid_argument(std::string("StillnessParams.") + name +
                                " must be positive and finite, is " + std::to_string(value));
  }
}

}  // namespace

StillnessResult detect_stillness(const ImuRecording& recording, const StillnessParams& params) {
  check_param(params.window_s, "window_s");
  check_param(params.max_rate_rad_s, "max_rate_rad_s");
  check_param(params.max_gyro_std_rad_s, "max_gyro_std_rad_s");
  check_param(params.max_acc_std_mps2, "max_acc_std_mps2");
  check_param(params.max_acc_norm_error_mps2, "max_acc_norm_error_mps2");
  if (!std::isfinite(params.min_duration_s) || params.min_duration_s < 0.0) {
    throw std::invalid_argument("StillnessParams.min_duration_s must be finite and >= 0");
  }
  StillnessResult result;
  if (recording.gyr.empty()) return result;
  const std::int64_t t0 = recording.gyr.front().t_ns;
  const std::int64_t window_ns = std::max<std::int64_t>(1, s_to_ns(params.window_s));
  const bool with_acc = !recording.acc.empty();

  std::size_t gi = 0;
  std::size_t ai = 0;
  const std::size_t ng = recording.gyr.size();
  const std::size_t na = recording.acc.size();
  while (gi < ng) {
    // The window holding the next gyro sample (gaps simply skip empty windows).
    const std::int64_t k = (recording.gyr[gi].t_ns - t0) / window_ns;
    const std::int64_t w_start = t0 + k * window_ns;
    const std::int64_t w_end = w_start + window_ns;
    Moments gyr;
    StillnessWindow w;
    w.start_ns = recording.gyr[gi].t_ns;
    bool finite = true;
    while (gi < ng && recording.gyr[gi].t_ns < w_end) {
      finite = finite && recording.gyr[gi].v.allFinite();
      gyr.add(recording.gyr[gi].v);
      w.end_ns = recording.gyr[gi].t_ns;
      ++gi;
    }
    Moments acc;
    while (ai < na && recording.acc[ai].t_ns < w_start) ++ai;
    while (ai < na && recording.acc[ai].t_ns < w_end) {
      finite = finite && recording.acc[ai].v.allFinite();
      acc.add(recording.acc[ai].v);
      ++ai;
    }
    w.gyr_samples = gyr.n;
    w.acc_samples = acc.n;
    w.mean_rate_rad_s = gyr.mean().norm();
    w.gyro_std_rad_s = gyr.max_std();
    if (acc.n > 0) {
      w.acc_std_mps2 = acc.max_std();
      w.acc_norm_error_mps2 = acc.mean().norm() - kGravity;
    }
    // Comparisons are written so that NaN makes the window not still.
    w.still = finite && gyr.n >= params.min_window_samples &&
              w.mean_rate_rad_s <= params.max_rate_rad_s &&
              w.gyro_std_rad_s <= params.max_gyro_std_rad_s;
    if (with_acc) {
      // A window without accelerometer samples (a dropout) cannot confirm rest.
      w.still = w.still && acc.n >= 2 && w.acc_std_mps2 <= params.max_acc_std_mps2 &&
                std::abs(w.acc_norm_error_mps2) <= params.max_acc_norm_error_mps2;
    }
    result.windows.push_back(w);
  }

  // Merge consecutive still windows (adjacent in time: no skipped window between them).
  const std::int64_t min_ns = s_to_ns(params.min_duration_s);
  std::optional<StillInterval> open;
  std::int64_t last_window_index = -2;
  auto close = [&] {
    if (open && open->end_ns - open->start_ns >= min_ns) result.intervals.push_back(*open);
    open.reset();
  };
  for (const StillnessWindow& w : result.windows) {
    const std::int64_t index = (w.start_ns - t0) / window_ns;
    if (!w.still || index != last_window_index + 1) close();
    if (w.still) {
      if (!open) open = StillInterval{w.start_ns, w.end_ns};
      open->end_ns = w.end_ns;
    }
    last_window_index = index;
  }
  close();
  return result;
}

}  // namespace imurig::est
