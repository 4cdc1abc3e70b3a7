#include "rig/analysis/allan_report.hpp"

#include <fmt/format.h>

#include <algorithm>
#include <cmath>
#include <limits>
#include <stdexcept>

#include "rig/io/float_format.hpp"

namespace imurig::analysis {
namespace {

using est::ImuTriad;
using est::NoiseTerm;
using est::TermStatus;

constexpr std::array<const char*, 3> kColors = {"#d62728", "#2ca02c", "#1f77b4"};  // x, y, z

std::string sig3(double v) {
  return fmt::format("{:.3g}", v);
}

// "1.23e-05", "<4.5e-06" (upper bound), "-" (disabled).
std::string term_text(const est::TermEstimate& e, double factor) {
  switch (e.status) {
    case TermStatus::kIdentified:
    case TermStatus::kGiven:
      return sig3(e.value * factor);
    case TermStatus::kUpperBound:
      return "<" + sig3(e.value * factor);
    case TermStatus::kDisabled:
      break;
  }
  return "-";
}

io::ResultTable triad_table(const TriadAnalysis& t, bool conventional) {
  std::vector<io::Column> columns = {{"axis"}};
  for (NoiseTerm term : est::kNoiseTerms) {
    const std::string unit(conventional ? est::conventional_unit(t.triad, term).unit
                                        : est::si_unit(t.triad, term));
    columns.push_back({std::string(est::symbol(term)) + " [" + unit + "]"});
  }
  io::ResultTable table(std::move(columns));
  const std::array<std::string, 3> names = axis_columns(t.triad);
  for (std::size_t a = 0; a < 3; ++a) {
    std::vector<io::Cell> row = {names[a]};
    for (NoiseTerm term : est::kNoiseTerms) {
      const double factor = conventional ? est::conventional_unit(t.triad, term).factor : 1.0;
      row.emplace_back(term_text(t.terms[a][term], factor));
    }
    table.add_row(std::move(row));
  }
  return table;
}

void check_not_constant(std::span<const TriadSample> samples, int axis, const std::string& column) {
  const double first = samples.front().v[axis];
  for (const TriadSample& s : samples) {
    if (s.v[axis] != first) return;
  }
  throw std::runtime_error("column " + column + " is constant (" + io::format_shortest(first) +
                           " at every sample): its Allan deviation is zero, nothing to identify");
}

}  // namespace

std::array<std::string, 3> axis_columns(ImuTriad triad) {
  if (triad == ImuTriad::kGyro) return {"gx", "gy", "gz"};
  return {"ax", "ay", "az"};
}

double uniform_sample_period(std::span<const TriadSample> samples, std::string_view sensor,
                             std::int64_t min_samples) {
  const auto n = static_cast<std::int64_t>(samples.size());
  if (n < std::max<std::int64_t>(min_samples, 2)) {
    throw std::runtime_error(std::string(sensor) + ": " + std::to_string(n) +
                             " samples; the Allan analysis needs at least " +
                             std::to_string(std::max<std::int64_t>(min_samples, 2)) +
                             " (record too short)");
  }
  std::vector<std::int64_t> steps(samples.size() - 1);
  for (std::size_t i = 1; i < samples.size(); ++i) {
    steps[i - 1] = samples[i].t_ns - samples[i - 1].t_ns;
  }
  std::vector<std::int64_t> sorted = steps;
  std::nth_element(sorted.begin(), sorted.begin() + static_cast<std::ptrdiff_t>(sorted.size() / 2),
                   sorted.end());
  const double median = static_cast<double>(sorted[sorted.size() / 2]);
  for (std::size_t i = 0; i < steps.size(); ++i) {
    const auto step = static_cast<double>(steps[i]);
    if (step < 0.5 * median || step > 1.5 * median) {
      throw std::runtime_error(
          std::string(sensor) + ": not uniformly sampled: step of " +
          io::format_shortest(step * 1e-9) +
          " s after t = " + io::format_shortest(ns_to_s(samples[i].t_ns)) + " s (median step " +
          io::format_shortest(median * 1e-9) +
          " s); the Allan analysis needs equally spaced samples (split the record at gaps)");
    }
  }
  return ns_to_s(samples.back().t_ns - samples.front().t_ns) / static_cast<double>(n - 1);
}

AllanAnalysis analyse_static_record(const ImuRecording& recording,
                                    const AllanAnalysisOptions& options) {
  if (!options.gyro && !options.acc) {
    throw std::invalid_argument("Allan analysis: no sensor selected (gyro, acc)");
  }
  struct Request {
    ImuTriad triad;
    const std::vector<TriadSample>* samples;
    const char* name;
  };
  std::vector<Request> requests;
  if (options.gyro) requests.push_back({ImuTriad::kGyro, &recording.gyr, "gyro"});
  if (options.acc) requests.push_back({ImuTriad::kAcc, &recording.acc, "accelerometer"});

  AllanAnalysis out;
  for (NoiseTerm t : est::kNoiseTerms) {
    for (ImuTriad tr : {ImuTriad::kGyro, ImuTriad::kAcc}) {
      for (est::AxisNoise& axis : out.model.triad(tr).axes) axis[t].status = TermStatus::kDisabled;
    }
  }

  double rate_hz = 0.0;
  std::vector<est::AllanSeries> channels;
  std::vector<double> periods;
  for (const Request& r : requests) {
    if (r.samples->empty()) {
      throw std::runtime_error(std::string("the record has no ") + r.name + " samples");
    }
  }
  for (const Request& r : requests) {
    periods.push_back(uniform_sample_period(*r.samples, r.name, options.min_samples));
    const std::array<std::string, 3> cols = axis_columns(r.triad);
    for (int a = 0; a < 3; ++a) {
      check_not_constant(*r.samples, a, cols[static_cast<std::size_t>(a)]);
      channels.push_back({{}, *r.samples, a});
    }
  }

  // One batch per sensor (the sample periods may differ), three channels each.
  for (std::size_t r = 0; r < requests.size(); ++r) {
    TriadAnalysis t;
    t.triad = requests[r].triad;
    t.tau0_s = periods[r];
    t.samples = static_cast<std::int64_t>(requests[r].samples->size());
    const std::vector<est::AllanCurve> curves = est::overlapping_allan_batch(
        std::span(channels).subspan(3 * r, 3), t.tau0_s, options.allan, options.threads);
    const std::array<std::string, 3> cols = axis_columns(t.triad);
    for (std::size_t a = 0; a < 3; ++a) {
      t.curves[a] = curves[a];
      try {
        t.terms[a] = est::identify_noise_terms(t.curves[a], options.identify);
      } catch (const std::invalid_argument& e) {
        throw std::runtime_error("column " + cols[a] + ": " + e.what());
      }
      out.model.triad(t.triad).axes[a] = est::axis_noise(t.terms[a]);
    }
    if (r == 0) rate_hz = 1.0 / t.tau0_s;
    out.triads.push_back(std::move(t));
  }
  out.model.update_rate_hz = rate_hz;
  return out;
}

io::ResultTable conventional_table(const TriadAnalysis& triad) {
  return triad_table(triad, true);
}

io::ResultTable si_table(const TriadAnalysis& triad) {
  return triad_table(triad, false);
}

io::ResultTable terms_table(const AllanAnalysis& analysis) {
  io::ResultTable table({{"sensor"},
                         {"axis"},
                         {"term"},
                         {"status"},
                         {"value_si"},
                         {"lower_si"},
                         {"upper_si"},
                         {"unit_si"},
                         {"value_ieee952"},
                         {"lower_ieee952"},
                         {"upper_ieee952"},
                         {"unit_ieee952"},
                         {"window_lower_s"},
                         {"window_upper_s"},
                         {"points"},
                         {"slope"},
                         {"residual"}});
  for (const TriadAnalysis& t : analysis.triads) {
    const std::array<std::string, 3> names = axis_columns(t.triad);
    for (std::size_t a = 0; a < 3; ++a) {
      for (NoiseTerm term : est::kNoiseTerms) {
        const est::TermEstimate& e = t.terms[a][term];
        const est::ConventionalUnit conv = est::conventional_unit(t.triad, term);
        const bool has_value = e.status != TermStatus::kDisabled;
        const bool fitted = e.status == TermStatus::kIdentified;
        const auto num = [](bool ok, double v) {
          return ok ? io::number_or_missing(v) : io::Cell{};
        };
        table.add_row({std::string(est::to_string(t.triad)), names[a],
                       std::string(est::to_string(term)), std::string(est::to_string(e.status)),
                       num(has_value, e.value), num(has_value, e.lower), num(has_value, e.upper),
                       std::string(est::si_unit(t.triad, term)),
                       num(has_value, e.value * conv.factor), num(has_value, e.lower * conv.factor),
                       num(has_value, e.upper * conv.factor), std::string(conv.unit),
                       num(fitted, e.window.lower_s), num(fitted, e.window.upper_s),
                       fitted ? io::Cell{static_cast<std::int64_t>(e.points)} : io::Cell{},
                       num(fitted, e.slope), num(fitted, e.residual)});
      }
    }
  }
  return table;
}

std::string curves_csv(const TriadAnalysis& t) {
  const std::array<std::string, 3> names = axis_columns(t.triad);
  std::string out = "tau_s";
  for (const std::string& n : names) out += "," + n;
  for (const std::string& n : names) out += "," + n + "_lower," + n + "_upper";
  out += '\n';
  const std::size_t rows = t.curves[0].points.size();
  for (std::size_t i = 0; i < rows; ++i) {
    io::append_shortest(out, t.curves[0].points[i].tau_s);
    for (std::size_t a = 0; a < 3; ++a) {
      out += ',';
      io::append_shortest(out, t.curves[a].points[i].adev);
    }
    for (std::size_t a = 0; a < 3; ++a) {
      out += ',';
      io::append_shortest(out, t.curves[a].points[i].adev_lower);
      out += ',';
      io::append_shortest(out, t.curves[a].points[i].adev_upper);
    }
    out += '\n';
  }
  return out;
}

io::PlotSpec allan_plot(const TriadAnalysis& t) {
  const bool gyro = t.triad == ImuTriad::kGyro;
  const std::array<std::string, 3> names = axis_columns(t.triad);
  io::PlotSpec spec;
  spec.title = std::string("Allan deviation, ") + (gyro ? "gyroscope" : "accelerometer") +
               " (overlapping, " +
               fmt::format("{:.3g}", static_cast<double>(t.samples) * t.tau0_s / 3600.0) +
               " h at " + fmt::format("{:.4g}", 1.0 / t.tau0_s) + " Hz; dashed: fitted terms)";
  spec.x_label = "averaging time tau [s]";
  spec.y_label = gyro ? "Allan deviation sigma(tau) [rad/s]" : "Allan deviation sigma(tau) [m/s^2]";
  spec.log_x = true;
  spec.log_y = true;
  spec.key = "outside right top";
  spec.width_px = 1100;
  double y_min = std::numeric_limits<double>::infinity();
  double y_max = 0.0;
  const double tau_min = t.curves[0].points.front().tau_s;
  const double tau_max = t.curves[0].points.back().tau_s;
  for (std::size_t a = 0; a < 3; ++a) {
    io::PlotSeries band;
    band.style = io::PlotStyle::kBand;
    band.color = kColors[a];
    io::PlotSeries data;
    data.title = names[a];
    data.style = io::PlotStyle::kLinesPoints;
    data.color = kColors[a];
    data.line_width = 1.0;
    for (const est::AllanPoint& p : t.curves[a].points) {
      band.x.push_back(p.tau_s);
      band.y_lower.push_back(p.adev_lower);
      band.y_upper.push_back(p.adev_upper);
      band.y.push_back(p.adev);
      data.x.push_back(p.tau_s);
      data.y.push_back(p.adev);
      if (p.adev > 0.0) y_min = std::min(y_min, p.adev_lower > 0.0 ? p.adev_lower : p.adev);
      y_max = std::max(y_max, p.adev_upper);
    }
    spec.series.push_back(std::move(band));
    spec.series.push_back(std::move(data));
  }
  // Asymptotes over the whole τ range of the data, 40 points per line.
  for (std::size_t a = 0; a < 3; ++a) {
    for (NoiseTerm term : est::kNoiseTerms) {
      const est::TermEstimate& e = t.terms[a][term];
      if (e.status != TermStatus::kIdentified) continue;
      io::PlotSeries line;
      line.title = names[a] + " " + std::string(est::symbol(term)) + " = " + sig3(e.value) + " " +
                   std::string(est::si_unit(t.triad, term));
      line.style = io::PlotStyle::kLines;
      line.color = kColors[a];
      line.dashed = true;
      line.line_width = 1.2;
      for (int k = 0; k <= 40; ++k) {
        const double tau = tau_min * std::pow(tau_max / tau_min, k / 40.0);
        line.x.push_back(tau);
        line.y.push_back(t.terms[a].asymptote_adev(term, tau));
      }
      spec.series.push_back(std::move(line));
    }
  }
  if (y_max > 0.0 && std::isfinite(y_min)) spec.y_range = std::pair{y_min / 3.0, y_max * 3.0};
  spec.x_range = std::pair{tau_min / 1.5, tau_max * 1.5};
  return spec;
}

}  // namespace imurig::analysis
