#include "rig/report/run_plots.hpp"

#include <array>
#include <cmath>
#include <limits>

#include "estimators/quaternion.hpp"
#include "estimators/types.hpp"

namespace imurig::report {
namespace {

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
  spec.width_px = 800;
  spec.height_px = 500;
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

constexpr std::array<const char*, 3> kAxisNames = {"x", "y", "z"};
constexpr std::array<const char*, 3> kAxisColors = {"#d62728", "#2ca02c", "#1f77b4"};

}  // namespace

std::string line_color(std::size_t index) {
  static constexpr std::array<const char*, 8> kColors = {
      "#1f77b4", "#ff7f0e", "#2ca02c", "#d62728", "#9467bd", "#8c564b", "#e377c2", "#17becf"};
  return kColors[index % kColors.size()];
}

io::PlotSpec attitude_plot(AttitudeAngle angle, std::span<const est::TruthSample> truth,
                           std::span<const EstimatorLine> lines, const std::string& title) {
  io::PlotSpec spec = time_spec(title, angle == AttitudeAngle::kYaw ? "yaw [deg]" : "pitch [deg]");
  const std::int64_t t0 = first_time(truth, lines);
  for (std::size_t i = 0; i < lines.size(); ++i) {
    io::PlotSeries s;
    s.title = lines[i].label;
    s.color = line_color(i);
    const std::size_t k = stride_of(lines[i].estimates.size());
    for (std::size_t j = 0; j < lines[i].estimates.size(); j += k) {
      push_angle(s, seconds_from(lines[i].estimates[j].t_ns, t0),
                 angle_deg(angle, lines[i].estimates[j].q_wb));
    }
    spec.series.push_back(std::move(s));
  }
  io::PlotSeries t;
  t.title = "truth";
  t.color = "#000000";
  t.dashed = true;
  t.line_width = 2.0;
  const std::size_t k = stride_of(truth.size());
  for (std::size_t j = 0; j < truth.size(); j += k) {
    push_angle(t, seconds_from(truth[j].t_ns, t0), angle_deg(angle, truth[j].q_wb));
  }
  spec.series.push_back(std::move(t));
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
  spec.width_px = 700;
  spec.height_px = 650;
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

io::PlotSpec rate_plot(std::span<const XyLine> lines, const std::string& title,
                       const std::string& y_label) {
  io::PlotSpec spec;
  spec.title = title;
  spec.x_label = "table rate [deg/s]";
  spec.y_label = y_label;
  spec.width_px = 800;
  spec.height_px = 500;
  for (std::size_t i = 0; i < lines.size(); ++i) {
    io::PlotSeries s;
    s.title = lines[i].label;
    s.color = line_color(i);
    s.style = io::PlotStyle::kLinesPoints;
    s.x = lines[i].x;
    s.y = lines[i].y;
    spec.series.push_back(std::move(s));
  }
  return spec;
}

}  // namespace imurig::report
