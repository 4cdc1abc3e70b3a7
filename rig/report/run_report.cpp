#include "rig/report/run_report.hpp"

#include <fmt/format.h>

#include <algorithm>
#include <atomic>
#include <exception>
#include <optional>
#include <string>
#include <thread>
#include <utility>
#include <vector>

#include "rig/analysis/allan_report.hpp"
#include "rig/analysis/stored_run.hpp"
#include "rig/io/float_format.hpp"
#include "rig/io/gnuplot.hpp"
#include "rig/io/text_file.hpp"
#include "rig/report/html.hpp"
#include "rig/report/run_data.hpp"
#include "rig/report/run_plots.hpp"
#include "rig/report/run_tables.hpp"

namespace imurig::report {
namespace fs = std::filesystem;
namespace {

// Queues `spec` for dir/<sub>/<stem>.{dat,gp,png,svg} and returns the figure's HTML at once;
// render_all() then runs gnuplot for every queued figure on worker threads (gnuplot is the
// report's main cost, one process per figure), adding the files to `out` in queue order.
class FigureWriter {
 public:
  FigureWriter(fs::path dir, std::string sub, const ReportOptions& options, ReportOutput& out)
      : dir_(std::move(dir)), sub_(std::move(sub)), options_(options), out_(out) {
    fs::create_directories(dir_ / sub_);
  }

  std::string figure(io::PlotSpec spec, const std::string& stem, const std::string& caption) {
    jobs_.push_back({std::move(spec), dir_ / sub_ / stem});
    const std::string src = sub_ + "/" + stem + "." + std::string(extension(options_.format));
    const std::string other =
        sub_ + "/" + stem + (options_.format == ImageFormat::kPng ? ".svg" : ".png");
    return html_figure(src, caption) + "<p class=\"note\"><a href=\"" + html_escape(other) + "\">" +
           (options_.format == ImageFormat::kPng ? "SVG" : "PNG") + "</a> · <a href=\"" +
           html_escape(sub_ + "/" + stem + ".dat") + "\">data</a> · <a href=\"" +
           html_escape(sub_ + "/" + stem + ".gp") + "\">gnuplot script</a></p>\n";
  }

  /// Throws the first error (in queue order) after every worker has finished.
  void render_all() {
    std::vector<io::PlotFiles> files(jobs_.size());
    std::vector<std::exception_ptr> errors(jobs_.size());
    std::atomic<std::size_t> next{0};
    auto work = [&] {
      for (std::size_t i = next++; i < jobs_.size(); i = next++) {
        try {
          files[i] = io::render_plot(jobs_[i].spec, jobs_[i].stem);
        } catch (...) {
          errors[i] = std::current_exception();
        }
      }
    };
    unsigned threads =
        options_.threads != 0 ? options_.threads : std::thread::hardware_concurrency();
    threads = std::max(1u, std::min(threads, static_cast<unsigned>(jobs_.size())));
    std::vector<std::thread> workers;
    for (unsigned t = 1; t < threads; ++t) workers.emplace_back(work);
    work();
    for (std::thread& w : workers) w.join();
    for (const std::exception_ptr& e : errors) {
      if (e) std::rethrow_exception(e);
    }
    for (const io::PlotFiles& f : files) {
      out_.files.insert(out_.files.end(), {f.data, f.script, f.png, f.svg});
    }
    jobs_.clear();
  }

 private:
  struct Job {
    io::PlotSpec spec;
    fs::path stem;
  };
  fs::path dir_;
  std::string sub_;
  const ReportOptions& options_;
  ReportOutput& out_;
  std::vector<Job> jobs_;
};

std::string rotation_figures(const RunReportData& d, FigureWriter& fig) {
  std::string html;
  const std::vector<est::TruthSample> no_truth;
  const std::span<const est::TruthSample> truth =
      d.truth ? std::span<const est::TruthSample>(d.truth->series) : no_truth;
  for (const char* mode : {"paper", "aligned"}) {
    std::vector<const EstimatorSeries*> in_mode;
    for (const EstimatorSeries& s : d.series) {
      if (s.analysis.init_mode == mode && !s.estimates.empty()) in_mode.push_back(&s);
    }
    if (in_mode.empty()) continue;
    std::vector<EstimatorLine> lines;
    for (const EstimatorSeries* s : in_mode) lines.push_back({s->analysis.estimator, s->estimates});
    html += fmt::format("<h3>Init mode {}</h3>\n", html_escape(mode));
    const std::string m(mode);
    html +=
        fig.figure(attitude_plot(AttitudeAngle::kYaw, truth, lines, "yaw, init " + m), "yaw_" + m,
                   "Yaw of each estimator against the truth (paper Fig. 6), init " + m);
    html += fig.figure(attitude_plot(AttitudeAngle::kPitch, truth, lines, "pitch, init " + m),
                       "pitch_" + m,
                       "Pitch of each estimator against the truth (paper Fig. 9), init " + m);
    if (d.decoded) {
      html += fig.figure(container_acceleration_plot(d.decoded->imu.acc, lines,
                                                     "container-frame acceleration, init " + m),
                         "acc_" + m,
                         "Container-frame acceleration, x axis of R(q) f + g, against the truth, "
                         "zero on the turntable "
                         "(paper Fig. 7), init " +
                             m);
    }
    for (const EstimatorLine& l : lines) {
      html += fig.figure(gyro_bias_plot(l, truth, "gyro bias of " + l.label + ", init " + m),
                         "bias_" + l.label + "_" + m,
                         "Gyro-bias estimate of " + l.label + " (paper Figs. 8 and 10), init " + m +
                             (d.truth && d.truth->has_gyro_bias ? ", true bias dashed"
                                                                : "; the true bias is not known"));
    }
  }
  if (d.decoded && d.decoded->imu.has_magnetometer()) {
    html += "<h3>Magnetometer</h3>\n";
    html += fig.figure(mag_circle_plot(d.decoded->imu.mag, stored_hard_iron(d.calibrations)),
                       "mag_circle",
                       "Magnetometer x-y before and after the hard-iron removal (paper Fig. 4)");
  }
  return html;
}

std::string static_figures(const RunReportData& d, FigureWriter& fig) {
  std::string html;
  if (!d.allan) return html;
  for (const analysis::TriadAnalysis& t : d.allan->allan.triads) {
    const bool gyro = t.triad == est::ImuTriad::kGyro;
    const std::string name = gyro ? "gyr" : "acc";
    html += fmt::format("<h3>{}</h3>\n", gyro ? "Gyroscope" : "Accelerometer");
    html += fig.figure(analysis::allan_plot(t), "allan_" + name,
                       std::string("Allan deviation with the fitted terms (paper Fig. ") +
                           (gyro ? "2" : "3") + ")");
    html += "<p>Noise terms, IEEE 952 units (paper Table " + std::string(gyro ? "2" : "3") +
            " layout):</p>\n" + html_table(analysis::conventional_table(t));
  }
  return html;
}

}  // namespace

std::string run_figure_dir(const db::RunRecord& run) {
  return "run-" + std::to_string(run.run_number);
}

void write_run_page(db::Store& store, const db::RunRecord& run, const fs::path& dir,
                    const std::string& page_name, const std::string& back_link,
                    const ReportOptions& options, ReportOutput& out) {
  RunDataOptions data_options;
  data_options.estimators = options.estimators;
  data_options.threads = options.threads;
  const RunReportData d = load_run_report_data(store, run, data_options);

  const std::string title = "Report of " + analysis::describe_run(run);
  std::string body;
  if (!back_link.empty()) {
    body += "<nav><a href=\"" + html_escape(back_link) + "\">campaign report</a></nav>\n";
  }
  body += "<h1>" + html_escape(title) + "</h1>\n";
  body += "<h2>Run</h2>\n" + html_key_values(run_metadata(d));
  if (!d.notes.empty()) {
    body += "<ul class=\"note\">\n";
    for (const std::string& n : d.notes) body += "<li>" + html_escape(n) + "</li>\n";
    body += "</ul>\n";
  }
  FigureWriter fig(dir, run_figure_dir(run), options, out);
  if (run.kind == db::RunKind::kStatic) {
    body += "<h2>Noise models</h2>\n" + html_table(noise_model_table(d.noise_models));
    body += "<h2>Allan deviation</h2>\n" + static_figures(d, fig);
  } else {
    body += "<h2>Calibration</h2>\n" + html_table(calibration_table(d.calibrations));
    body +=
        "<h2>Metrics</h2>\n<p class=\"note\">Newest analysis per estimator and init mode. "
        "q_rmse_*: RMSE of each quaternion component (paper Table 5, unscaled); the others "
        "are ours (design.md §5).</p>\n" +
        html_table(metrics_table(d.series));
    body += "<h2>Figures</h2>\n" + rotation_figures(d, fig);
  }
  fig.render_all();
  const fs::path page = dir / page_name;
  io::write_text_file(page, html_page(title, body));
  out.pages.push_back(page);
}

ReportOutput write_run_report(db::Store& store, const db::RunRecord& run, const fs::path& dir,
                              const ReportOptions& options) {
  fs::create_directories(dir);
  ReportOutput out;
  out.index = dir / "index.html";
  write_run_page(store, run, dir, "index.html", "", options, out);
  return out;
}

}  // namespace imurig::report
