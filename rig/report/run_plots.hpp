// The plots of a run report, as data (io::PlotSpec) for rig/io/gnuplot: each builder takes the
// decoded samples, the truth and the estimators' per-sample output and returns one figure in the
// layout of the paper's figure it mirrors. Times are seconds from the first gyro sample; angles in
// degrees, rates in °/s (edges of the system). Long series are thinned to at most
// kMaxPlotPoints points per line (every k-th sample): the figures stay light in SVG and HTML.
#pragma once

#include <cstddef>
#include <optional>
#include <span>
#include <string>
#include <vector>

#include "estimators/metrics.hpp"
#include "estimators/recording.hpp"
#include "rig/analysis/hard_iron.hpp"
#include "rig/io/gnuplot.hpp"

namespace imurig::report {

inline constexpr std::size_t kMaxPlotPoints = 1500;

/// One estimator's output as a plot line.
struct EstimatorLine {
  std::string label;  // e.g. "ESKF"
  std::span<const est::EstimateSample> estimates;
};

enum class AttitudeAngle { kYaw, kPitch };

/// A time window in seconds from the first gyro sample.
struct TimeWindow {
  double begin_s = 0.0;
  double end_s = 0.0;
};

/// Yaw (paper Fig. 6) or pitch (Fig. 9) of every estimator against the truth over time; with a
/// window, only the samples inside it (thinned to kMaxPlotPoints there, not over the record).
io::PlotSpec attitude_plot(AttitudeAngle angle, std::span<const est::TruthSample> truth,
                           std::span<const EstimatorLine> lines, const std::string& title,
                           const std::optional<TimeWindow>& window = std::nullopt);

/// The zoom of a rotation record: from 2 s before the table starts turning (the first truth
/// sample in motion) over `revolutions` revolutions at `rate_dps` plus the ramp. A whole
/// 600 s record at 270 °/s wraps yaw 450 times: drawn whole it is a solid block. None when the
/// truth never moves or the rate is not positive.
std::optional<TimeWindow> first_revolutions_window(std::span<const est::TruthSample> truth,
                                                   double rate_dps, double revolutions);

/// Total attitude error (the angle of q_est ⊗ q_true⁻¹, docs/estimators.md) of every estimator
/// over time, each estimate against the truth sample at or before it.
io::PlotSpec attitude_error_plot(std::span<const est::TruthSample> truth,
                                 std::span<const EstimatorLine> lines, const std::string& title);

/// One estimator's gyro-bias estimate per axis over time (Figs. 8 and 10), with the true bias
/// (dashed) when every truth sample carries it.
io::PlotSpec gyro_bias_plot(const EstimatorLine& line, std::span<const est::TruthSample> truth,
                            const std::string& title);

/// Container-frame acceleration on the x axis (Fig. 7): x of R(q_est)·f_B + g_W of every
/// estimator at each accelerometer sample (estimate at or before it), against the truth, zero on
/// a turntable whose axis carries the sensor (the stored truth has no acceleration, so the
/// centripetal term of an off-axis mounting is not in it).
io::PlotSpec container_acceleration_plot(std::span<const TriadSample> acc,
                                         std::span<const EstimatorLine> lines,
                                         const std::string& title);

/// Magnetometer x-y before and after the hard-iron removal (Fig. 4), with the fitted circle.
/// `raw_mag` as measured (not calibrated).
io::PlotSpec mag_circle_plot(std::span<const TriadSample> raw_mag,
                             const analysis::HardIronEstimate& hard_iron);

/// One estimator's error at each commanded rate over the repeats of a campaign: the mean and
/// the smallest and largest value of the runs at that rate.
struct RateSpread {
  std::string label;
  std::vector<double> rate_dps;
  std::vector<double> mean;
  std::vector<double> min;
  std::vector<double> max;
  std::vector<int> runs;
};

/// The campaign summary: each estimator's mean against the commanded rate (log axis, ticks at
/// the rates) with bars from the smallest to the largest repeat, the estimators shifted apart
/// a little so their bars do not hide each other.
io::PlotSpec rate_spread_plot(std::span<const RateSpread> lines, const std::string& title,
                              const std::string& y_label);

/// Stable line colour of the i-th estimator.
std::string line_color(std::size_t index);

}  // namespace imurig::report
