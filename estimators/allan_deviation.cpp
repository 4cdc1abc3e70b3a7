#include "estimators/allan_deviation.hpp"

#include <algorithm>
#include <atomic>
#include <cmath>
#include <exception>
#include <stdexcept>
#include <string>
#include <thread>

#include "estimators/allan_statistics.hpp"

namespace imurig::est {
namespace {

void check_period(double tau0_s) {
  if (!(std::isfinite(tau0_s) && tau0_s > 0.0)) {
    throw std::invalid_argument("Allan deviation: sample period must be finite and > 0, got " +
                                std::to_string(tau0_s) + " s");
  }
}

void check_options(const AllanOptions& o) {
  if (o.points_per_decade < 1 || o.points_per_decade > 1000) {
    throw std::invalid_argument("Allan deviation: points_per_decade must be in [1, 1000], got " +
                                std::to_string(o.points_per_decade));
  }
  if (!(o.max_m_fraction > 0.0 && o.max_m_fraction <= 0.5)) {
    throw std::invalid_argument("Allan deviation: max_m_fraction must be in (0, 0.5]");
  }
  if (!(o.confidence > 0.0 && o.confidence < 1.0)) {
    throw std::invalid_argument("Allan deviation: confidence must be in (0, 1)");
  }
}

// The integrated, mean-removed series x (M = n + 1 points, units of samples). The mean is
// summed with Neumaier's compensation, so a large offset (1 g on an accelerometer axis) costs
// no precision in the differences.
template <typename Series>
std::vector<double> phase_from_rate(const Series& y, std::size_t n) {
  double sum = 0.0;
  double compensation = 0.0;
  for (std::size_t i = 0; i < n; ++i) {
    const double v = y[i];
    if (!std::isfinite(v)) {
      throw std::invalid_argument("Allan deviation: sample " + std::to_string(i) +
                                  " is not finite");
    }
    const double t = sum + v;
    compensation += std::abs(sum) >= std::abs(v) ? (sum - t) + v : (v - t) + sum;
    sum = t;
  }
  const double mean = (sum + compensation) / static_cast<double>(n);
  std::vector<double> x(n + 1);
  x[0] = 0.0;
  for (std::size_t i = 0; i < n; ++i) x[i + 1] = x[i] + (y[i] - mean);
  return x;
}

// Σ_{j<count} (x[s j + 2m] − 2 x[s j + m] + x[s j])² with stride s. Four independent
// accumulators keep the loop free of a serial dependency (and let the compiler pair lanes);
// the order of summation is fixed, so results are reproducible.
double second_difference_sum(const std::vector<double>& x, std::size_t count, std::size_t m,
                             std::size_t stride) {
  const double* p0 = x.data();
  const double* p1 = p0 + m;
  const double* p2 = p0 + 2 * m;
  double s0 = 0.0, s1 = 0.0, s2 = 0.0, s3 = 0.0;
  std::size_t j = 0;
  if (stride == 1) {
    for (; j + 4 <= count; j += 4) {
      const double d0 = p2[j] - 2.0 * p1[j] + p0[j];
      const double d1 = p2[j + 1] - 2.0 * p1[j + 1] + p0[j + 1];
      const double d2 = p2[j + 2] - 2.0 * p1[j + 2] + p0[j + 2];
      const double d3 = p2[j + 3] - 2.0 * p1[j + 3] + p0[j + 3];
      s0 += d0 * d0;
      s1 += d1 * d1;
      s2 += d2 * d2;
      s3 += d3 * d3;
    }
  }
  for (; j < count; ++j) {
    const std::size_t k = j * stride;
    const double d = p2[k] - 2.0 * p1[k] + p0[k];
    s0 += d * d;
  }
  return (s0 + s1) + (s2 + s3);
}

AllanPoint make_point(std::int64_t m, double tau0_s, double sum, std::int64_t terms, double edf,
                      double confidence) {
  AllanPoint p;
  p.m = m;
  p.tau_s = static_cast<double>(m) * tau0_s;
  const auto md = static_cast<double>(m);
  p.avar = sum / (2.0 * md * md * static_cast<double>(terms));
  p.adev = std::sqrt(p.avar);
  p.terms = terms;
  p.edf = edf;
  const VarianceInterval ci = variance_interval(p.avar, edf, confidence);
  p.adev_lower = std::sqrt(ci.lower);
  p.adev_upper = std::sqrt(ci.upper);
  return p;
}

// Sums only (no statistics): safe to run on worker threads.
struct RawCurve {
  std::vector<std::int64_t> m;
  std::vector<double> sums;
};

RawCurve overlapping_sums(const std::vector<double>& x, const std::vector<std::int64_t>& ms) {
  RawCurve raw{ms, {}};
  raw.sums.reserve(ms.size());
  const std::size_t points = x.size();
  for (const std::int64_t m : ms) {
    const auto mu = static_cast<std::size_t>(m);
    raw.sums.push_back(second_difference_sum(x, points - 2 * mu, mu, 1));
  }
  return raw;
}

AllanCurve overlapping_curve(const RawCurve& raw, std::int64_t n, double tau0_s,
                             double confidence) {
  AllanCurve curve;
  curve.tau0_s = tau0_s;
  curve.samples = n;
  curve.overlapping = true;
  curve.confidence = confidence;
  curve.points.reserve(raw.m.size());
  for (std::size_t i = 0; i < raw.m.size(); ++i) {
    const std::int64_t m = raw.m[i];
    const std::int64_t terms = n + 1 - 2 * m;
    curve.points.push_back(make_point(m, tau0_s, raw.sums[i], terms,
                                      overlapping_allan_edf(PowerLawNoise::kWhiteFm, n + 1, m),
                                      confidence));
  }
  return curve;
}

template <typename Series>
AllanCurve overlapping_impl(const Series& y, std::size_t n, double tau0_s,
                            const AllanOptions& options) {
  check_period(tau0_s);
  const auto ns = static_cast<std::int64_t>(n);
  const std::vector<std::int64_t> ms = allan_averaging_factors(ns, options);
  const std::vector<double> x = phase_from_rate(y, n);
  return overlapping_curve(overlapping_sums(x, ms), ns, tau0_s, options.confidence);
}

}  // namespace

std::vector<std::int64_t> allan_averaging_factors(std::int64_t samples,
                                                  const AllanOptions& options) {
  check_options(options);
  if (samples < 4) {
    throw std::invalid_argument("Allan deviation: needs at least 4 samples, got " +
                                std::to_string(samples));
  }
  const auto max_m =
      static_cast<std::int64_t>(std::floor(static_cast<double>(samples) * options.max_m_fraction));
  if (max_m < 1) {
    throw std::invalid_argument("Allan deviation: " + std::to_string(samples) +
                                " samples leave no averaging factor m <= n * max_m_fraction");
  }
  std::vector<std::int64_t> ms;
  if (!options.m_values.empty()) {
    for (std::size_t i = 0; i < options.m_values.size(); ++i) {
      const std::int64_t m = options.m_values[i];
      if (m < 1 || m > max_m) {
        throw std::invalid_argument("Allan deviation: m_values[" + std::to_string(i) +
                                    "] = " + std::to_string(m) + " is outside [1, " +
                                    std::to_string(max_m) + "]");
      }
      if (i > 0 && m <= options.m_values[i - 1]) {
        throw std::invalid_argument("Allan deviation: m_values must increase strictly (index " +
                                    std::to_string(i) + ")");
      }
    }
    return options.m_values;
  }
  if (options.octave) {
    for (std::int64_t m = 1; m <= max_m; m *= 2) ms.push_back(m);
    return ms;
  }
  for (int k = 0;; ++k) {
    const auto m = static_cast<std::int64_t>(
        std::llround(std::pow(10.0, static_cast<double>(k) / options.points_per_decade)));
    if (m > max_m) break;
    if (ms.empty() || m > ms.back()) ms.push_back(m);
  }
  return ms;
}

AllanCurve overlapping_allan(std::span<const double> rate, double tau0_s,
                             const AllanOptions& options) {
  return overlapping_impl(rate, rate.size(), tau0_s, options);
}

AllanCurve nonoverlapping_allan(std::span<const double> rate, double tau0_s,
                                const AllanOptions& options) {
  check_period(tau0_s);
  const auto n = static_cast<std::int64_t>(rate.size());
  const std::vector<std::int64_t> ms = allan_averaging_factors(n, options);
  const std::vector<double> x = phase_from_rate(rate, rate.size());
  AllanCurve curve;
  curve.tau0_s = tau0_s;
  curve.samples = n;
  curve.overlapping = false;
  curve.confidence = options.confidence;
  for (const std::int64_t m : ms) {
    const std::int64_t averages = n / m;
    const auto mu = static_cast<std::size_t>(m);
    const double sum = second_difference_sum(x, static_cast<std::size_t>(averages - 1), mu, mu);
    curve.points.push_back(make_point(m, tau0_s, sum, averages - 1,
                                      nonoverlapping_allan_edf(averages), options.confidence));
  }
  return curve;
}

std::vector<AllanCurve> overlapping_allan_batch(std::span<const AllanSeries> channels,
                                                double tau0_s, const AllanOptions& options,
                                                unsigned threads) {
  check_period(tau0_s);
  const std::size_t count = channels.size();
  std::vector<std::vector<std::int64_t>> grids(count);
  for (std::size_t c = 0; c < count; ++c) {
    try {
      grids[c] = allan_averaging_factors(static_cast<std::int64_t>(channels[c].size()), options);
    } catch (const std::invalid_argument& e) {
      throw std::invalid_argument("channel " + std::to_string(c) + ": " + e.what());
    }
  }

  // Workers compute only the sums (pure arithmetic, no shared state but their own slot); the
  // statistics are added afterwards on this thread.
  std::vector<RawCurve> raw(count);
  std::vector<std::exception_ptr> errors(count);
  std::atomic<std::size_t> next{0};
  const auto work = [&] {
    for (std::size_t c = next++; c < count; c = next++) {
      try {
        const std::vector<double> x = phase_from_rate(channels[c], channels[c].size());
        raw[c] = overlapping_sums(x, grids[c]);
      } catch (...) {
        errors[c] = std::current_exception();
      }
    }
  };
  unsigned workers = threads == 0 ? std::max(1u, std::thread::hardware_concurrency()) : threads;
  workers = static_cast<unsigned>(std::min<std::size_t>(workers, count));
  if (workers <= 1) {
    work();
  } else {
    std::vector<std::thread> pool;
    pool.reserve(workers - 1);
    for (unsigned w = 1; w < workers; ++w) pool.emplace_back(work);
    work();
    for (std::thread& t : pool) t.join();
  }

  std::vector<AllanCurve> curves;
  curves.reserve(count);
  for (std::size_t c = 0; c < count; ++c) {
    if (errors[c]) {
      try {
        std::rethrow_exception(errors[c]);
      } catch (const std::invalid_argument& e) {
        throw std::invalid_argument("channel " + std::to_string(c) + ": " + e.what());
      }
    }
    curves.push_back(overlapping_curve(raw[c], static_cast<std::int64_t>(channels[c].size()),
                                       tau0_s, options.confidence));
  }
  return curves;
}

}  // namespace imurig::est
