#include "rig/report/run_report.hpp"

#include <fmt/format.h>

#include <algorithm>
#include <optional>
#include <string>
#include <utility>
#include <vector>

#include "rig/analysis/allan_report.hpp"
#include "rig/analysis/stored_run.hpp"
#include "rig/io/float_format.hpp"
#include "rig/io/gnuplot.hpp"
#include "rig/io/text_file.hpp"
#include "rig/report/figure_batch.hpp"
#include "rig/report/html.hpp"
#include "rig/report/json_fields.hpp"
#include "rig/report/run_data.hpp"
#include "rig/report/run_plots.hpp"
#include "rig/report/run_tables.hpp"

namespace imurig::report {
namespace fs = std::filesystem;
namespace {

// What the figures of one page share: the batch, the figures' directory, the page.
struct PageFigures {
  FigureBatch& batch;
  std::string sub;
  PageBuilder& page;

  std::string figure(io::PlotSpec spec, const std::string& stem, const std::string& caption) {
    return batch.figure(std::move(spec), sub, stem, caption);
  }
};

void attitude_figures(const RunReportData& d, std::span<const est::TruthSample> truth,
                      const std::vector<EstimatorLine>& lines, const std::string& m,
                      PageFigures& fig) {
  const std::optional<TimeWindow> zoom = first_revolutions_window(
      truth, d.run.rate_dps, std::min(3.0, d.run.revolutions.value_or(3.0)));
  const std::string zoom_text =
      zoom ? fmt::format("{:.0f}–{:.0f} s", zoom->begin_s, zoom->end_s) : std::string();
  std::string row;
  row += fig.figure(attitude_plot(AttitudeAngle::kYaw, truth, lines, "yaw, init " + m), "yaw_" + m,
                    "Yaw of each estimator against the truth, whole record (paper Figs. 6 and 9)");
  if (zoom) {
    row += fig.figure(
        attitude_plot(AttitudeAngle::kYaw, truth, lines, "yaw, first revolutions, init " + m, zoom),
        "yaw_" + m + "_zoom", "Yaw over the first revolutions of the motion (" + zoom_text + ")");
  }
  row +=
      fig.figure(attitude_plot(AttitudeAngle::kPitch, truth, lines, "pitch, init " + m),
                 "pitch_" + m, "Pitch of each estimator against the truth (paper Figs. 6 and 9)");
  if (zoom) {
    row += fig.figure(attitude_plot(AttitudeAngle::kPitch, truth, lines,
                                    "pitch, first revolutions, init " + m, zoom),
                      "pitch_" + m + "_zoom",
                      "Pitch over the first revolutions of the motion (" + zoom_text + ")");
  }
  if (!truth.empty()) {
    row += fig.figure(attitude_error_plot(truth, lines, "total attitude error, init " + m),
                      "error_" + m,
                      "Total attitude error of each estimator against time (the angle of "
                      "q_est ⊗ q_true⁻¹)");
  }
  if (d.decoded) {
    row += fig.figure(
        container_acceleration_plot(d.decoded->imu.acc, lines,
                                    "container-frame acceleration, init " + m),
        "acc_" + m,
        "Container-frame acceleration, x axis of R(q) f + g, against the truth, zero on the "
        "turntable (paper Fig. 7)");
  }
  fig.page.add(html_figure_row(row));
}

void rotation_figures(const RunReportData& d, PageFigures& fig) {
  const std::vector<est::TruthSample> no_truth;
  const std::span<const est::TruthSample> truth =
      d.truth ? std::span<const est::TruthSample>(d.truth->series) : no_truth;
  for (const char* mode : {"paper", "aligned"}) {
    std::vector<EstimatorLine> lines;
    for (const EstimatorSeries& s : d.series) {
      if (s.analysis.init_mode == mode && !s.estimates.empty()) {
        lines.push_back({s.analysis.estimator, s.estimates});
      }
    }
    if (lines.empty()) continue;
    const std::string m(mode);
    fig.page.subsection("Attitude, init " + m);
    attitude_figures(d, truth, lines, m, fig);
    fig.page.subsection("Gyro-bias estimates, init " + m);
    std::string row;
    for (const EstimatorLine& l : lines) {
      row += fig.figure(gyro_bias_plot(l, truth, "gyro bias of " + l.label + ", init " + m),
                        "bias_" + l.label + "_" + m,
                        "Gyro-bias estimate of " + l.label + " (paper Figs. 8 and 10)" +
                            (d.truth && d.truth->has_gyro_bias ? ", true bias dashed"
                                                               : "; the true bias is not known"));
    }
    fig.page.add(html_figure_row(row));
  }
  if (d.decoded && d.decoded->imu.has_magnetometer()) {
    fig.page.subsection("Magnetometer");
    fig.page.add(html_figure_row(fig.figure(
        mag_circle_plot(d.decoded->imu.mag, stored_hard_iron(d.calibrations)), "mag_circle",
        "Magnetometer x-y before and after the hard-iron removal (paper Fig. 4)")));
  }
}

void static_figures(const RunReportData& d, PageFigures& fig) {
  if (!d.allan) return;
  for (const analysis::TriadAnalysis& t : d.allan->allan.triads) {
    const bool gyro = t.triad == est::ImuTriad::kGyro;
    const std::string name = gyro ? "gyr" : "acc";
    fig.page.subsection(gyro ? "Gyroscope" : "Accelerometer");
    fig.page.add(html_figure_row(
        fig.figure(analysis::allan_plot(t), "allan_" + name,
                   std::string("Allan deviation with the fitted terms (paper Fig. ") +
                       (gyro ? "2" : "3") + ")")));
    fig.page.add("<p>Noise terms, IEEE 952 units (paper Table " + std::string(gyro ? "2" : "3") +
                 " layout):</p>\n" + html_table(analysis::conventional_table(t)));
  }
}

std::vector<std::pair<std::string, std::string>> rows_of(const std::vector<Field>& fields) {
  std::vector<std::pair<std::string, std::string>> rows;
  for (const Field& f : fields) rows.emplace_back(f.label, f.value);
  return rows;
}

void calibration_section(const RunReportData& d, PageBuilder& page) {
  page.section("Calibration");
  if (d.calibrations.empty()) {
    page.add("<p>No calibration stored.</p>\n");
    return;
  }
  // Newest first: a re-analysis stores new calibrations; the old ones stay in the database.
  std::string cards;
  for (auto it = d.calibrations.rbegin(); it != d.calibrations.rend(); ++it) {
    cards += html_key_values(rows_of(calibration_fields(*it)), calibration_heading(*it));
  }
  page.add("<div class=\"cards\">\n" + cards + "</div>\n");
}

void options_section(const RunReportData& d, PageBuilder& page) {
  page.section("Analysis options");
  const std::vector<OptionGroup> groups = option_groups(d.series);
  if (groups.empty()) {
    page.add("<p>No analysis stored.</p>\n");
    return;
  }
  page.add(
      "<p class=\"note\">The pipeline options of the analyses shown (docs/estimators.md, "
      "Initialisation and Metrics).</p>\n");
  std::string cards;
  for (const OptionGroup& g : groups) {
    std::string who;
    for (const std::string& w : g.used_by) who += (who.empty() ? "" : ", ") + w;
    cards += html_key_values(rows_of(json_fields(g.options, "options")),
                             groups.size() == 1 ? "every analysis shown" : who);
  }
  page.add("<div class=\"cards\">\n" + cards + "</div>\n");
  std::string params;
  std::vector<std::string> seen;
  for (const EstimatorSeries& s : d.series) {
    const std::string key = s.analysis.estimator + "|" + s.analysis.params.dump();
    if (std::find(seen.begin(), seen.end(), key) != seen.end()) continue;
    seen.push_back(key);
    params += html_key_values(rows_of(json_fields(s.analysis.params, "parameters")),
                              s.analysis.estimator + " (init " + s.analysis.init_mode + ")");
  }
  if (!params.empty()) {
    page.add("<details><summary>Estimator parameters</summary>\n<div class=\"cards\">\n" + params +
             "</div></details>\n");
  }
}

void metrics_section(const RunReportData& d, PageBuilder& page) {
  page.section("Metrics");
  page.add(
      "<p class=\"note\">Newest analysis per estimator and init mode. The paper's Table 5: RMSE "
      "of each quaternion component, unscaled (the paper prints them ×100). Ours, in degrees: "
      "the total attitude error (the angle of q_est ⊗ q_true⁻¹) over the whole record, the "
      "motion and the late window (t > 60 s), its heading and inclination parts during the "
      "motion, the yaw and pitch errors over the record, and the settling time after the "
      "motion (docs/estimators.md, "
      "Metrics).</p>\n");
  page.add(html_table(paper_metrics_table(d.series)));
  page.add(html_table(our_metrics_table(d.series)));
}

}  // namespace

std::string run_figure_dir(const db::RunRecord& run) {
  return "run-" + std::to_string(run.run_number);
}

void write_run_page(db::Store& store, const db::RunRecord& run, const fs::path& dir,
                    const std::string& page_name, const std::string& back_link,
                    const ReportOptions& options, FigureBatch& figures, ReportOutput& out) {
  RunDataOptions data_options;
  data_options.estimators = options.estimators;
  data_options.threads = options.threads;
  const RunReportData d = load_run_report_data(store, run, data_options);

  PageBuilder page("Report of " + analysis::describe_run(run));
  if (!back_link.empty()) page.back_link(back_link, "campaign report");
  page.section("Run");
  page.add(html_key_values(run_metadata(d)));
  if (!d.notes.empty()) {
    std::string notes = "<ul class=\"note\">\n";
    for (const std::string& n : d.notes) notes += "<li>" + html_escape(n) + "</li>\n";
    page.add(notes + "</ul>\n");
  }
  PageFigures fig{figures, run_figure_dir(run), page};
  if (run.kind == db::RunKind::kStatic) {
    page.section("Noise models");
    page.add(html_table(noise_model_table(d.noise_models)));
    for (const db::NoiseModelRecord& m : d.noise_models) {
      page.add("<details><summary>" + html_escape(m.sensor + " model (" + m.method + ")") +
               "</summary>\n" + html_key_values(rows_of(json_fields(m.model, "model"))) +
               "</details>\n");
    }
    page.section("Allan deviation");
    static_figures(d, fig);
  } else {
    calibration_section(d, page);
    options_section(d, page);
    metrics_section(d, page);
    page.section("Figures");
    rotation_figures(d, fig);
  }
  const fs::path page_file = dir / page_name;
  io::write_text_file(page_file, page.page());
  out.pages.push_back(page_file);
}

ReportOutput write_run_report(db::Store& store, const db::RunRecord& run, const fs::path& dir,
                              const ReportOptions& options) {
  fs::create_directories(dir);
  ReportOutput out;
  out.index = dir / "index.html";
  FigureBatch figures(dir, options);
  write_run_page(store, run, dir, "index.html", "", options, figures, out);
  figures.render_all(out);
  return out;
}

}  // namespace imurig::report
