#include "rig/report/run_plots.hpp"

#include <algorithm>
#include <array>
#include <cmath>
#include <limits>

#include "estimators/quaternion.hpp"
#include "estimators/types.hpp"
#include "rig/io/float_format.hpp"

namespace imurig::report {
namespace {

// Drawn at about the size the page shows them (two to a row of 1200 px), so the text stays
// readable without zooming.
constexpr int kFigureWidthPx = 640;
constexpr int kFigureHeightPx = 420;
constexpr int kFigureFontPt = 11;

std::size_t stride_of(std::size_t n) {
  return n <= kMaxPlotPoints ? 1 : (n + kMaxPlotPoints - 1) / kMaxPlotPoints;
}

double seconds_from(std::int64_t t_ns, std::int64_t t0_ns) {
  return static_cast<double>(t_ns - t0_ns) * 1e-9;
}

double angle_deg(AttitudeAngle angle, const Quat& q_wb) {
  const Vec3 e = euler_zyx(q_wb);
  return (angle == AttitudeAngle::kYaw ? e.x() : e.y()) * kRadToDeg;
}

io::PlotSpec time_spec(const std::string& title, const std::string& y_label) {
  io::PlotSpec spec;
  spec.title = title;
  spec.x_label = "time since the first gyro sample [s]";
  spec.y_label = y_label;
  spec.width_px = kFigureWidthPx;
  spec.height_px = kFigureHeightPx;
  spec.font_pt = kFigureFontPt;
  return spec;
}

std::int64_t first_time(std::span<const est::TruthSample> truth,
                        std::span<const EstimatorLine> lines) {
  if (!truth.empty()) return truth.front().t_ns;
  for (const EstimatorLine& l : lines) {
    if (!l.estimates.empty()) return l.estimates.front().t_ns;
  }
  return 0;
}

// Appends (x, y), with an undefined point first where the angle wraps across ±180°: gnuplot
// breaks the line there instead of drawing a vertical stroke through the plot.
void push_angle(io::PlotSeries& s, double x, double y_deg) {
  if (!s.y.empty() && std::isfinite(s.y.back()) && std::abs(y_deg - s.y.back()) > 180.0) {
    s.x.push_back(x);
    s.y.push_back(std::numeric_limits<double>::quiet_NaN());
  }
  s.x.push_back(x);
  s.y.push_back(y_deg);
}

// Indices [lo, hi) of the samples inside `window` (all without one); samples sorted by time.
template <typename Samples>
std::pair<std::size_t, std::size_t> index_range(const Samples& samples, std::int64_t t0,
                                                const std::optional<TimeWindow>& window) {
  if (!window) return {0, samples.size()};
  std::size_t lo = 0;
  while (lo < samples.size() && seconds_from(samples[lo].t_ns, t0) < window->begin_s) ++lo;
  std::size_t hi = lo;
  while (hi < samples.size() && seconds_from(samples[hi].t_ns, t0) <= window->end_s) ++hi;
  return {lo, hi};
}

constexpr std::array<const char*, 3> kAxisNames = {"x", "y", "z"};
constexpr std::array<const char*, 3> kAxisColors = {"#d62728", "#2ca02c", "#1f77b4"};

}  // namespace

std::string line_color(std::size_t index) {
  static constexpr std::array<const char*, 8> kColors = {
      "#1f77b4", "#ff7f0e", "#2ca02c", "#d62728", "#9467bd", "#8c564b", "#e377c2", "#17becf"};
  return kColors[index % kColors.size()];
}

io::PlotSpec attitude_plot(AttitudeAngle angle, std::span<const est::TruthSample> truth,
                           std::span<const EstimatorLine> lines, const std::string& title,
                           const std::optional<TimeWindow>& window) {
  io::PlotSpec spec = time_spec(title, angle == AttitudeAngle::kYaw ? "yaw [deg]" : "pitch [deg]");
  const std::int64_t t0 = first_time(truth, lines);
  auto add_line = [&](io::PlotSeries& s, auto samples) {
    const auto [lo, hi] = index_range(samples, t0, window);
    const std::size_t k = stride_of(hi - lo);
    for (std::size_t j = lo; j < hi; j += k) {
      push_angle(s, seconds_from(samples[j].t_ns, t0), angle_deg(angle, samples[j].q_wb));
    }
  };
  for (std::size_t i = 0; i < lines.size(); ++i) {
    io::PlotSeries s;
    s.title = lines[i].label;
    s.color = line_color(i);
    add_line(s, lines[i].estimates);
    spec.series.push_back(std::move(s));
  }
  io::PlotSeries t;
  t.title = "truth";
  t.color = "#000000";
  t.dashed = true;
  t.line_width = 2.0;
  add_line(t, truth);
  spec.series.push_back(std::move(t));
  if (window) spec.x_range = std::make_pair(window->begin_s, window->end_s);
  if (angle == AttitudeAngle::kYaw) {
    spec.y_range = std::make_pair(-180.0, 180.0);
    spec.extra_commands.push_back("set ytics 90");
  }
  spec.key = "outside bottom center horizontal";
  return spec;
}

std::optional<TimeWindow> first_revolutions_window(std::span<const est::TruthSample> truth,
                                                   double rate_dps, double revolutions) {
  if (truth.empty() || !(rate_dps > 0.0) || !(revolutions > 0.0)) return std::nullopt;
  constexpr double kMovingRadS = 1.0 * kDegToRad;  // well above a resting table's read-back noise
  const auto moving = std::find_if(truth.begin(), truth.end(), [](const est::TruthSample& t) {
    return t.in_motion || t.table_rate_rad_s > kMovingRadS;
  });
  if (moving == truth.end()) return std::nullopt;
  const double start_s = seconds_from(moving->t_ns, truth.front().t_ns);
  const double end_of_record_s = seconds_from(truth.back().t_ns, truth.front().t_ns);
  // N revolutions take N·360/rate plus half the ramp (rate / acceleration): at the campaigns'
  // default 180 °/s² the ramp to 360 °/s is 2 s, so 3 s more covers it with a margin.
  const double length_s = revolutions * 360.0 / rate_dps + 3.0;
  return TimeWindow{std::max(0.0, start_s - 2.0), std::min(end_of_record_s, start_s + length_s)};
}

io::PlotSpec attitude_error_plot(std::span<const est::TruthSample> truth,
                                 std::span<const EstimatorLine> lines, const std::string& title) {
  io::PlotSpec spec = time_spec(title, "total attitude error [deg]");
  const std::int64_t t0 = first_time(truth, lines);
  for (std::size_t i = 0; i < lines.size(); ++i) {
    io::PlotSeries s;
    s.title = lines[i].label;
    s.color = line_color(i);
    const std::span<const est::EstimateSample> e = lines[i].estimates;
    const std::size_t k = stride_of(e.size());
    std::size_t at = 0;  // the last truth sample at or before the estimate
    for (std::size_t j = 0; j < e.size() && !truth.empty(); j += k) {
      if (e[j].t_ns < truth.front().t_ns) continue;
      while (at + 1 < truth.size() && truth[at + 1].t_ns <= e[j].t_ns) ++at;
      s.x.push_back(seconds_from(e[j].t_ns, t0));
      s.y.push_back(est::attitude_error_angles(truth[at].q_wb, e[j].q_wb).total_rad * kRadToDeg);
    }
    spec.series.push_back(std::move(s));
  }
  spec.y_range = std::make_pair(0.0, 180.0);
  spec.key = "outside bottom center horizontal";
  // The error spans from a fraction of a degree to 180° (q0 = identity, paper init): a log
  // axis would hide the start, so the linear axis keeps 0–180 and the tables give the RMSEs.
  spec.extra_commands.push_back("set ytics 30");
  return spec;
}

io::PlotSpec gyro_bias_plot(const EstimatorLine& line, std::span<const est::TruthSample> truth,
                            const std::string& title) {
  io::PlotSpec spec = time_spec(title, "gyro bias [deg/s]");
  const std::int64_t t0 = first_time(truth, std::span(&line, 1));
  const std::size_t k = stride_of(line.estimates.size());
  for (std::size_t a = 0; a < 3; ++a) {
    io::PlotSeries s;
    s.title = std::string("b_") + kAxisNames[a];
    s.color = kAxisColors[a];
    for (std::size_t j = 0; j < line.estimates.size(); j += k) {
      s.x.push_back(seconds_from(line.estimates[j].t_ns, t0));
      s.y.push_back(line.estimates[j].gyro_bias(static_cast<Eigen::Index>(a)) * kRadToDeg);
    }
    spec.series.push_back(std::move(s));
  }
  bool known = !truth.empty();
  for (const est::TruthSample& t : truth) known = known && t.gyro_bias_rad_s.has_value();
  if (known) {
    const std::size_t kt = stride_of(truth.size());
    for (std::size_t a = 0; a < 3; ++a) {
      io::PlotSeries s;
      s.title = std::string("true b_") + kAxisNames[a];
      s.color = kAxisColors[a];
      s.dashed = true;
      for (std::size_t j = 0; j < truth.size(); j += kt) {
        s.x.push_back(seconds_from(truth[j].t_ns, t0));
        s.y.push_back((*truth[j].gyro_bias_rad_s)(static_cast<Eigen::Index>(a)) * kRadToDeg);
      }
      spec.series.push_back(std::move(s));
    }
  }
  return spec;
}

io::PlotSpec container_acceleration_plot(std::span<const TriadSample> acc,
                                         std::span<const EstimatorLine> lines,
                                         const std::string& title) {
  io::PlotSpec spec = time_spec(title, "x of R(q) f + g [m/s^2]");
  const std::int64_t t0 = first_time({}, lines);
  const Vec3 g = gravity_world();
  const std::size_t k = stride_of(acc.size());
  for (std::size_t i = 0; i < lines.size(); ++i) {
    io::PlotSeries s;
    s.title = lines[i].label;
    s.color = line_color(i);
    const std::span<const est::EstimateSample> e = lines[i].estimates;
    std::size_t at = 0;  // last estimate with t_ns <= the accelerometer time
    for (std::size_t j = 0; j < acc.size(); j += k) {
      if (e.empty() || acc[j].t_ns < e.front().t_ns) continue;
      while (at + 1 < e.size() && e[at + 1].t_ns <= acc[j].t_ns) ++at;
      const Vec3 a_world = e[at].q_wb * acc[j].v + g;
      s.x.push_back(seconds_from(acc[j].t_ns, t0));
      s.y.push_back(a_world.x());
    }
    spec.series.push_back(std::move(s));
  }
  if (!acc.empty()) {
    io::PlotSeries zero;
    zero.title = "truth (0)";
    zero.color = "#000000";
    zero.dashed = true;
    zero.x = {seconds_from(acc.front().t_ns, t0), seconds_from(acc.back().t_ns, t0)};
    zero.y = {0.0, 0.0};
    spec.series.push_back(std::move(zero));
  }
  return spec;
}

io::PlotSpec mag_circle_plot(std::span<const TriadSample> raw_mag,
                             const analysis::HardIronEstimate& hard_iron) {
  io::PlotSpec spec;
  spec.title = "magnetometer x-y before and after the hard-iron removal";
  spec.x_label = "m_x [uT]";
  spec.y_label = "m_y [uT]";
  spec.equal_aspect = true;
  spec.width_px = kFigureWidthPx;
  spec.height_px = kFigureWidthPx;
  spec.font_pt = kFigureFontPt;
  spec.key = "outside bottom center horizontal";
  io::PlotSeries before;
  before.title = "as measured";
  before.style = io::PlotStyle::kPoints;
  before.color = "#ff7f0e";
  before.point_size = 0.3;
  io::PlotSeries after = before;
  after.title = hard_iron.applied ? "hard iron removed" : "not removed: " + hard_iron.reason;
  after.color = "#1f77b4";
  const std::size_t k = stride_of(raw_mag.size());
  for (std::size_t j = 0; j < raw_mag.size(); j += k) {
    before.x.push_back(raw_mag[j].v.x());
    before.y.push_back(raw_mag[j].v.y());
    if (hard_iron.applied) {
      after.x.push_back(raw_mag[j].v.x() - hard_iron.offset_uT.x());
      after.y.push_back(raw_mag[j].v.y() - hard_iron.offset_uT.y());
    }
  }
  spec.series.push_back(std::move(before));
  if (hard_iron.applied) {
    spec.series.push_back(std::move(after));
    io::PlotSeries circle;
    circle.title = "fitted circle (centred)";
    circle.color = "#000000";
    circle.dashed = true;
    for (int i = 0; i <= 180; ++i) {
      const double phi = 2.0 * kPi * i / 180.0;
      circle.x.push_back(hard_iron.radius_uT * std::cos(phi));
      circle.y.push_back(hard_iron.radius_uT * std::sin(phi));
    }
    spec.series.push_back(std::move(circle));
  }
  return spec;
}

io::PlotSpec rate_spread_plot(std::span<const RateSpread> lines, const std::string& title,
                              const std::string& y_label) {
  io::PlotSpec spec;
  spec.title = title;
  spec.x_label = "commanded table rate [deg/s]";
  spec.y_label = y_label;
  spec.width_px = kFigureWidthPx;
  spec.height_px = kFigureHeightPx;
  spec.font_pt = kFigureFontPt;
  spec.key = "outside bottom center horizontal";
  std::vector<double> rates;
  for (const RateSpread& l : lines) rates.insert(rates.end(), l.rate_dps.begin(), l.rate_dps.end());
  std::sort(rates.begin(), rates.end());
  rates.erase(std::unique(rates.begin(), rates.end()), rates.end());
  if (!rates.empty()) {
    std::string tics = "set xtics (";
    for (std::size_t i = 0; i < rates.size(); ++i) {
      tics += (i > 0 ? ", " : "") + io::format_shortest(rates[i]);
    }
    spec.extra_commands.push_back("set logscale x");
    spec.extra_commands.push_back(tics + ")");
    spec.extra_commands.push_back("set mxtics default");
    spec.x_range = std::make_pair(rates.front() / 1.25, rates.back() * 1.25);
  }
  spec.extra_commands.push_back("set yrange [0:*]");
  const double n = static_cast<double>(lines.size());
  for (std::size_t i = 0; i < lines.size(); ++i) {
    const RateSpread& l = lines[i];
    // 3 % apart on the log axis: bars at one rate stay distinct, rates stay far apart.
    const double shift = std::pow(1.03, static_cast<double>(i) - (n - 1.0) / 2.0);
    io::PlotSeries bars;
    bars.title = l.label;
    bars.color = line_color(i);
    bars.style = io::PlotStyle::kErrorBars;
    bars.point_size = 0.9;
    io::PlotSeries mean;
    mean.color = line_color(i);
    mean.line_width = 1.2;
    for (std::size_t j = 0; j < l.rate_dps.size(); ++j) {
      bars.x.push_back(l.rate_dps[j] * shift);
      bars.y.push_back(l.mean[j]);
      bars.y_lower.push_back(l.min[j]);
      bars.y_upper.push_back(l.max[j]);
    }
    mean.x = bars.x;
    mean.y = bars.y;
    spec.series.push_back(std::move(bars));
    spec.series.push_back(std::move(mean));
  }
  return spec;
}

}  // namespace imurig::report
