// The Allan analysis of a static record (`rig allan`): the overlapping Allan deviation of every
// axis of the gyro and the accelerometer, the five noise terms per axis, the noise model, and
// their presentation: the terms table in the layout of the paper's Tables 2–3, the curves as CSV
// and the log-log plot with the fitted asymptotes (the paper's Figs. 2–3).
#pragma once

#include <array>
#include <cstdint>
#include <span>
#include <string>
#include <string_view>
#include <vector>

#include "estimators/allan_deviation.hpp"
#include "estimators/allan_identification.hpp"
#include "estimators/noise_model.hpp"
#include "estimators/recording.hpp"
#include "rig/io/gnuplot.hpp"
#include "rig/io/result_table.hpp"

namespace imurig::analysis {

struct AllanAnalysisOptions {
  bool gyro = true;
  bool acc = true;
  est::AllanOptions allan;        // τ grid and point intervals
  est::IdentifyOptions identify;  // term windows and intervals (every axis)
  unsigned threads = 0;           // 0: one per core
  /// Fewest samples per sensor: below this the record is refused as too short.
  std::int64_t min_samples = 100;
};

struct TriadAnalysis {
  est::ImuTriad triad = est::ImuTriad::kGyro;
  double tau0_s = 0.0;
  std::int64_t samples = 0;
  std::array<est::AllanCurve, 3> curves;
  std::array<est::NoiseIdentification, 3> terms;
};

struct AllanAnalysis {
  std::vector<TriadAnalysis> triads;  // gyro first, as requested
  est::NoiseModel model;              // terms of triads not analysed are disabled (zero)
};

/// Mean sample period of a sensor stream, (t_last − t_first)/(n − 1). Throws
/// std::runtime_error naming `sensor` when it has fewer than `min_samples` samples or is not
/// uniformly sampled (a step outside [0.5, 1.5] × the median step: a gap or a rate change),
/// since the Allan variance needs equally spaced samples.
double uniform_sample_period(std::span<const TriadSample> samples, std::string_view sensor,
                             std::int64_t min_samples);

/// Analyses the requested triads of a static record. Throws std::runtime_error naming the
/// sensor or column at fault (missing sensor, too short, not uniform, a constant column).
AllanAnalysis analyse_static_record(const ImuRecording& recording,
                                    const AllanAnalysisOptions& options);

/// Column names of a triad's axes: gx, gy, gz or ax, ay, az.
std::array<std::string, 3> axis_columns(est::ImuTriad triad);

/// One row per axis, one column per term, in IEEE 952 units (the paper's Tables 2–3 layout; an
/// upper bound is shown as "<x", a disabled term as "-").
io::ResultTable conventional_table(const TriadAnalysis& triad);
/// The same in SI units.
io::ResultTable si_table(const TriadAnalysis& triad);
/// Long form for scripts: one row per triad, axis and term with status, value and interval in SI
/// and IEEE 952 units, window, points, free slope, residual.
io::ResultTable terms_table(const AllanAnalysis& analysis);

/// tau_s, then one column per axis (gx, gy, gz or ax, ay, az), then <axis>_lower,
/// <axis>_upper for each axis: the deviation and its confidence interval, SI units.
std::string curves_csv(const TriadAnalysis& triad);

/// Log-log plot of the three axes' deviation (points with their confidence band) and the
/// asymptote of every identified term (dashed), as the paper's Figs. 2–3.
io::PlotSpec allan_plot(const TriadAnalysis& triad);

}  // namespace imurig::analysis
