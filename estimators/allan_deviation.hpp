// Allan deviation of a uniformly sampled rate series (gyro in rad/s, accelerometer in m/s²):
// the overlapping estimator on a log or octave grid of averaging factors, the plain
// non-overlapping one, and a χ² confidence interval for every point.
//
// Method (IEEE 952-1997 Annex C; El-Sheimy, Hou, Niu 2008; NIST SP 1065 §5.2). From the n rate
// samples y[i] (period τ0) build the integrated series in units of samples
//   x[0] = 0,  x[i+1] = x[i] + (y[i] − ȳ)        (M = n + 1 phase points)
// (subtracting the mean keeps the running sum small, hence precise). Then, with τ = m τ0,
//   overlapping:      σ²(τ) = Σ_{k=0}^{M−2m−1} (x[k+2m] − 2x[k+m] + x[k])² / (2 m² (M − 2m))
//   non-overlapping:  σ²(τ) = Σ_{j=0}^{K−2} (x[(j+2)m] − 2x[(j+1)m] + x[jm])² / (2 m² (K − 1)),
//                     K = ⌊n/m⌋ averages
// (τ0 cancels: the second difference of x times τ0 is τ times the difference of two adjacent
// τ-averages). Each τ is one O(n) pass that vectorises; nothing is decimated.
//
// Confidence intervals: σ̂² ~ σ² χ²_ν/ν (allan_statistics.hpp) with ν the SP 1065 simple edf for
// white FM (overlapping) or 2(K−1)²/(3K−4) (non-overlapping); the identification of the noise
// terms re-derives its own intervals with the edf of each term's noise type.
//
// No I/O; the batch function may use threads (one channel per task).
#pragma once

#include <cstdint>
#include <span>
#include <vector>

#include "estimators/recording.hpp"

namespace imurig::est {

struct AllanOptions {
  /// Log grid: m = round(10^(k / points_per_decade)), k = 0, 1, …, duplicates dropped.
  int points_per_decade = 10;
  /// Octave grid instead: m = 1, 2, 4, 8, …
  bool octave = false;
  /// Largest m as a fraction of the sample count: m ≤ n · max_m_fraction (m ≤ n/4 by default:
  /// beyond it fewer than two independent τ-averages pairs remain).
  double max_m_fraction = 0.25;
  /// Explicit averaging factors (sorted, unique, each 1 ≤ m ≤ n · max_m_fraction); overrides
  /// the grid when not empty.
  std::vector<std::int64_t> m_values;
  /// Two-sided confidence of the per-point intervals.
  double confidence = 0.95;
};

struct AllanPoint {
  std::int64_t m = 0;       // averaging factor
  double tau_s = 0.0;       // τ = m τ0
  double avar = 0.0;        // σ²(τ), unit²
  double adev = 0.0;        // σ(τ), unit
  std::int64_t terms = 0;   // squared differences summed (M − 2m, or K − 1)
  double edf = 0.0;         // equivalent χ² degrees of freedom of avar
  double adev_lower = 0.0;  // confidence interval of adev
  double adev_upper = 0.0;
};

struct AllanCurve {
  double tau0_s = 0.0;
  std::int64_t samples = 0;  // n
  bool overlapping = true;
  double confidence = 0.95;
  std::vector<AllanPoint> points;  // increasing τ
};

/// The averaging factors of `options` for n samples. Throws std::invalid_argument for n < 4, a
/// bad grid option, or an explicit m outside [1, n · max_m_fraction] or not increasing.
std::vector<std::int64_t> allan_averaging_factors(std::int64_t samples,
                                                  const AllanOptions& options);

/// Overlapping Allan deviation of `rate` sampled every tau0_s. Throws std::invalid_argument
/// (naming the sample index) for a non-finite value, for fewer than 4 samples, or a tau0 that is
/// not finite and > 0. A constant series gives σ = 0 at every τ (not an error here).
AllanCurve overlapping_allan(std::span<const double> rate, double tau0_s,
                             const AllanOptions& options = {});

/// Non-overlapping ("normal") Allan deviation; same checks. Uses the same grid (m ≤ n/4 gives
/// at least 4 averages).
AllanCurve nonoverlapping_allan(std::span<const double> rate, double tau0_s,
                                const AllanOptions& options = {});

/// One channel for the batch function: either a plain series, or axis 0–2 of a triad in place.
struct AllanSeries {
  std::span<const double> values;
  std::span<const TriadSample> triad;
  int axis = -1;  // ≥ 0 selects triad[i].v[axis]; otherwise `values` is used

  std::size_t size() const { return axis >= 0 ? triad.size() : values.size(); }
  double operator[](std::size_t i) const { return axis >= 0 ? triad[i].v[axis] : values[i]; }
};

/// Overlapping Allan deviation of several channels of one sample period (e.g. the six axes of a
/// static record), on `threads` worker threads (0: one per core), one channel per task. The
/// result order follows `channels`. Same errors as overlapping_allan (the first channel at
/// fault is named by index).
std::vector<AllanCurve> overlapping_allan_batch(std::span<const AllanSeries> channels,
                                                double tau0_s, const AllanOptions& options = {},
                                                unsigned threads = 0);

}  // namespace imurig::est
