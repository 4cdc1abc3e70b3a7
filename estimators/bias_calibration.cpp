#include "estimators/bias_calibration.hpp"

#include <algorithm>
#include <array>
#include <charconv>
#include <cmath>
#include <limits>
#include <stdexcept>

#include "estimators/plausibility.hpp"

namespace imurig::est {
namespace {

std::string num(double v, int significant = 4) {
  if (std::isnan(v)) return "nan";
  std::array<char, 64> buf{};
  const auto r = std::to_chars(buf.data(), buf.data() + buf.size(), v, std::chars_format::general,
                               significant);
  return std::string(buf.data(), r.ptr);
}

const char* axis_name(int axis) {
  return axis == 0 ? "x" : axis == 1 ? "y" : "z";
}

// Mean, per-axis std and range of a set of triad samples (shifted sums: no cancellation for a
// large mean such as the accelerometer's g).
struct Stats {
  Vec3 shift = Vec3::Zero();
  Vec3 sum = Vec3::Zero();
  Vec3 sum_sq = Vec3::Zero();
  Vec3 lo = Vec3::Constant(std::numeric_limits<double>::infinity());
  Vec3 hi = Vec3::Constant(-std::numeric_limits<double>::infinity());
  std::size_t n = 0;

  void add(const Vec3& v) {
    if (n == 0) shift = v;
    const Vec3 d = v - shift;
    sum += d;
    sum_sq += d.cwiseProduct(d);
    lo = lo.cwiseMin(v);
    hi = hi.cwiseMax(v);
    ++n;
  }
  Vec3 mean() const { return shift + sum / static_cast<double>(n); }
  Vec3 std_dev() const {
    if (n < 2) return Vec3::Zero();
    const double nn = static_cast<double>(n);
    return ((sum_sq - sum.cwiseProduct(sum) / nn) / (nn - 1.0)).cwiseMax(0.0).cwiseSqrt();
  }
};

// Half-open time span [start_ns, end_ns).
struct Span {
  std::int64_t start_ns;
  std::int64_t end_ns;
};

void validate(const BiasCalibrationOptions& o) {
  auto positive = [](double v, const char* name) {
    if (!std::isfinite(v) || !(v > 0.0)) {
      throw std::invalid_argument(std::string("BiasCalibrationOptions.") + name +
                                  " must be positive and finite, is " + num(v));
    }
  };
  positive(o.first_window_s, "first_window_s");
  positive(o.max_mounting_angle_rad, "max_mounting_angle_rad");
  if (!std::isfinite(o.edge_margin_s) || o.edge_margin_s < 0.0) {
    throw std::invalid_argument("BiasCalibrationOptions.edge_margin_s must be finite and >= 0");
  }
  if (!std::isfinite(o.min_rest_s) || o.min_rest_s < 0.0) {
    throw std::invalid_argument("BiasCalibrationOptions.min_rest_s must be finite and >= 0");
  }
  if (!o.expected_rest_specific_force.allFinite()) {
    throw std::invalid_argument(
        "BiasCalibrationOptions.expected_rest_specific_force must be finite");
  }
}

BiasCalibration refuse(BiasCalibration out, BiasStatus status, std::string message) {
  out.status = status;
  out.message = std::move(message);
  return out;
}

// Refusal text for a non-finite or constant channel, or empty when the samples are usable.
std::pair<BiasStatus, std::string> check_channels(const Stats& s, bool finite, const char* sensor,
                                                  const char* unit) {
  if (!finite) return {BiasStatus::kNonFinite, std::string(sensor) + " sample is not finite"};
  for (int k = 0; k < 3; ++k) {
    if (s.n >= 2 && s.lo(k) == s.hi(k)) {
      return {BiasStatus::kConstantChannel,
              std::string(sensor) + " " + axis_name(k) + " is constant (" + num(s.lo(k), 6) + " " +
                  unit + ") over all " + std::to_string(s.n) +
                  " samples of the window: a stuck channel (a real sensor at rest shows its "
                  "noise)"};
    }
  }
  return {BiasStatus::kOk, {}};
}

}  // namespace

std::string_view to_string(BiasStatus status) {
  switch (status) {
    case BiasStatus::kOk:
      return "ok";
    case BiasStatus::kNoGyro:
      return "no_gyro";
    case BiasStatus::kTooShort:
      return "too_short";
    case BiasStatus::kTooFewSamples:
      return "too_few_samples";
    case BiasStatus::kNonFinite:
      return "non_finite";
    case BiasStatus::kConstantChannel:
      return "constant_channel";
    case BiasStatus::kNotAtRest:
      return "not_at_rest";
    case BiasStatus::kNoRest:
      return "no_rest";
    case BiasStatus::kMountingMismatch:
      return "mounting_mismatch";
  }
  return "?";
}

BiasCalibration calibrate_bias(const ImuRecording& recording,
                               const BiasCalibrationOptions& options) {
  validate(options);
  BiasCalibration out;
  out.mode = options.mode;
  if (recording.gyr.empty()) {
    return refuse(out, BiasStatus::kNoGyro, "the recording has no gyro samples");
  }
  const std::int64_t t0 = recording.gyr.front().t_ns;
  auto t_text = [t0](std::int64_t t_ns) { return "t = " + num(ns_to_s(t_ns - t0), 6) + " s"; };

  std::vector<Span> spans;
  Span acc_span{0, 0};  // kFirst: the accelerometer's own first window
  if (options.mode == BiasWindowMode::kFirst) {
    const std::size_t n = recording.gyr.size();
    const std::int64_t last = recording.gyr.back().t_ns;
    const double period_s = n > 1 ? ns_to_s(last - t0) / static_cast<double>(n - 1) : 0.0;
    const double duration_s = ns_to_s(last - t0) + period_s;
    if (duration_s < options.first_window_s - 0.5 * period_s) {
      return refuse(out, BiasStatus::kTooShort,
                    "the record is " + num(duration_s) + " s long, shorter than the first-" +
                        num(options.first_window_s) +
                        " s window; use a shorter window or the automatic rest detection");
    }
    spans.push_back({t0, t0 + s_to_ns(options.first_window_s)});
    if (!recording.acc.empty()) {
      const std::int64_t a0 = recording.acc.front().t_ns;
      acc_span = {a0, a0 + s_to_ns(options.first_window_s)};
    }
    if (options.check_first_window) {
      const StillnessResult still = detect_stillness(recording, options.stillness);
      for (const StillnessWindow& w : still.windows) {
        if (w.start_ns >= spans.front().end_ns) break;
        if (w.still || w.gyr_samples < options.stillness.min_window_samples) continue;
        return refuse(
            out, BiasStatus::kNotAtRest,
            "the first " + num(options.first_window_s) + " s are not at rest: at " +
                t_text(w.start_ns) + " the gyro reads " + num(w.mean_rate_rad_s * kRadToDeg) +
                " °/s (gate " + num(options.stillness.max_rate_rad_s * kRadToDeg) + "), gyro std " +
                num(w.gyro_std_rad_s * kRadToDeg) + " °/s (gate " +
                num(options.stillness.max_gyro_std_rad_s * kRadToDeg) + "), accelerometer std " +
                num(w.acc_std_mps2) + " m/s² (gate " + num(options.stillness.max_acc_std_mps2) +
                "); use the automatic rest detection or a shorter window");
      }
    }
  } else {
    const StillnessResult still = detect_stillness(recording, options.stillness);
    const std::int64_t margin = s_to_ns(options.edge_margin_s);
    double total_s = 0.0;
    for (const StillInterval& iv : still.intervals) {
      const std::int64_t start = iv.start_ns + margin;
      const std::int64_t end = iv.end_ns - margin;  // inclusive
      if (end < start) continue;
      spans.push_back({start, end + 1});
      total_s += ns_to_s(end - start);
    }
    if (spans.empty() || total_s < options.min_rest_s) {
      return refuse(out, BiasStatus::kNoRest,
                    "found " + num(total_s) + " s of rest in " + std::to_string(spans.size()) +
                        " phases (after trimming " + num(options.edge_margin_s) +
                        " s at each end); the bias needs at least " + num(options.min_rest_s) +
                        " s");
    }
  }

  // Gyro over the spans, each span also on its own (drift between rest phases).
  Stats gyr;
  bool gyr_finite = true;
  std::size_t gi = 0;
  for (const Span& span : spans) {
    Stats part;
    BiasInterval iv;
    iv.start_ns = span.start_ns;
    while (gi < recording.gyr.size() && recording.gyr[gi].t_ns < span.start_ns) ++gi;
    while (gi < recording.gyr.size() && recording.gyr[gi].t_ns < span.end_ns) {
      const Vec3& v = recording.gyr[gi].v;
      gyr_finite = gyr_finite && v.allFinite();
      // A finite spike beyond any MEMS gyro (plausibility.hpp) is no rest sample: skipped.
      if (gyr_finite && !plausible_gyr(v)) {
        ++gi;
        continue;
      }
      gyr.add(v);
      part.add(v);
      iv.end_ns = recording.gyr[gi].t_ns;
      ++gi;
    }
    if (part.n == 0) continue;
    iv.gyr_samples = part.n;
    iv.gyro_mean_rad_s = part.mean();
    out.intervals.push_back(iv);
    out.rest_s += ns_to_s(iv.end_ns - iv.start_ns);
  }
  if (gyr.n < options.min_samples) {
    return refuse(out, BiasStatus::kTooFewSamples,
                  std::to_string(gyr.n) + " gyro samples at rest; the bias needs at least " +
                      std::to_string(options.min_samples));
  }
  if (auto [status, text] = check_channels(gyr, gyr_finite, "gyro", "rad/s");
      status != BiasStatus::kOk) {
    return refuse(out, status, text);
  }
  out.gyr_samples = gyr.n;
  out.gyro_bias_rad_s = gyr.mean();
  out.gyro_std_rad_s = gyr.std_dev();
  out.gyro_bias_sigma_rad_s = out.gyro_std_rad_s / std::sqrt(static_cast<double>(gyr.n));
  for (const BiasInterval& a : out.intervals) {
    for (const BiasInterval& b : out.intervals) {
      out.gyro_interval_spread_rad_s =
          std::max(out.gyro_interval_spread_rad_s,
                   (a.gyro_mean_rad_s - b.gyro_mean_rad_s).cwiseAbs().maxCoeff());
    }
  }

  // Accelerometer over the same time spans (kFirst: its own first window).
  if (recording.acc.empty()) return out;
  Stats acc;
  bool acc_finite = true;
  const std::vector<Span> acc_spans =
      options.mode == BiasWindowMode::kFirst ? std::vector<Span>{acc_span} : spans;
  std::size_t ai = 0;
  for (const Span& span : acc_spans) {
    while (ai < recording.acc.size() && recording.acc[ai].t_ns < span.start_ns) ++ai;
    while (ai < recording.acc.size() && recording.acc[ai].t_ns < span.end_ns) {
      acc_finite = acc_finite && recording.acc[ai].v.allFinite();
      if (acc_finite && !plausible_acc(recording.acc[ai].v)) {
        ++ai;
        continue;
      }
      acc.add(recording.acc[ai].v);
      ++ai;
    }
  }
  if (acc.n < options.min_samples) {
    return refuse(out, BiasStatus::kTooFewSamples,
                  std::to_string(acc.n) +
                      " accelerometer samples at rest; the bias needs at least " +
                      std::to_string(options.min_samples));
  }
  if (auto [status, text] = check_channels(acc, acc_finite, "accelerometer", "m/s²");
      status != BiasStatus::kOk) {
    return refuse(out, status, text);
  }
  out.has_acc = true;
  out.acc_samples = acc.n;
  out.acc_mean_mps2 = acc.mean();
  out.acc_std_mps2 = acc.std_dev();
  out.acc_bias_sigma_mps2 = out.acc_std_mps2 / std::sqrt(static_cast<double>(acc.n));
  out.acc_norm_error_mps2 = out.acc_mean_mps2.norm() - kGravity;
  const Vec3& expected = options.expected_rest_specific_force;
  if (expected.norm() > 0.0) {
    const double c = out.acc_mean_mps2.dot(expected) / (out.acc_mean_mps2.norm() * expected.norm());
    out.mounting_angle_rad = std::acos(std::clamp(c, -1.0, 1.0));
    if (!(out.mounting_angle_rad <= options.max_mounting_angle_rad)) {
      return refuse(out, BiasStatus::kMountingMismatch,
                    "the accelerometer at rest points " + num(out.mounting_angle_rad * kRadToDeg) +
                        "° away from the assumed mounting's [" + num(expected.x()) + ", " +
                        num(expected.y()) + ", " + num(expected.z()) + "] m/s² (gate " +
                        num(options.max_mounting_angle_rad * kRadToDeg) +
                        "°): give the rest specific force of the actual mounting");
    }
    out.acc_bias_mps2 = out.acc_mean_mps2 - expected;
    out.acc_bias_determined = true;
  }
  return out;
}

}  // namespace imurig::est
