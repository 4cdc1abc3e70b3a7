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

/// Yaw (paper Fig. 6) or pitch (Fig. 9) of every estimator against the truth over time.
io::PlotSpec attitude_plot(AttitudeAngle angle, std::span<const est::TruthSample> truth,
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

/// y(x) lines, one per label (the campaign's RMSE against rate).
struct XyLine {
  std::string label;
  std::vector<double> x;
  std::vector<double> y;
};
io::PlotSpec rate_plot(std::span<const XyLine> lines, const std::string& title,
                       const std::string& y_label);

/// Stable line colour of the i-th estimator.
std::string line_color(std::size_t index);

}  // namespace imurig::report
