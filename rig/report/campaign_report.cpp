#include "rig/report/campaign_report.hpp"

#include <fmt/format.h>

#include <algorithm>
#include <cmath>
#include <map>
#include <string>
#include <utility>
#include <vector>

#include "db/metric_rows.hpp"
#include "rig/campaign/campaign_results.hpp"
#include "rig/exchange/damaged_run.hpp"
#include "rig/io/float_format.hpp"
#include "rig/io/text_file.hpp"
#include "rig/report/figure_batch.hpp"
#include "rig/report/html.hpp"
#include "rig/report/run_data.hpp"
#include "rig/report/run_report.hpp"

namespace imurig::report {
namespace fs = std::filesystem;
namespace {

std::vector<db::RunRecord> latest_attempts(const std::vector<db::RunRecord>& runs) {
  std::map<std::int64_t, db::RunRecord> by_slot;
  for (const db::RunRecord& r : runs) {
    auto it = by_slot.find(r.campaign_run_number);
    if (it == by_slot.end() || it->second.attempt < r.attempt) by_slot[r.campaign_run_number] = r;
  }
  std::vector<db::RunRecord> out;
  for (auto& [slot, r] : by_slot) out.push_back(std::move(r));
  return out;
}

std::string or_dash(const std::string& s) {
  return s.empty() ? "-" : s;
}

}  // namespace

std::vector<RateSpread> metric_by_rate(db::Store& store, db::CampaignId campaign,
                                       const std::string& init_mode,
                                       const std::vector<std::string>& estimators,
                                       SummaryMetric metric) {
  std::vector<std::string> order;
  std::map<std::string, std::map<double, std::vector<double>>> values;
  for (const db::RunRecord& r : latest_attempts(store.runs_of_campaign(campaign))) {
    if (r.kind != db::RunKind::kRotation) continue;
    // In the order stored (the registry's, as on the run pages, so an estimator keeps its
    // colour); the newest analysis of each (load_analyses is oldest first: the last one stays).
    std::vector<std::string> names;
    std::map<std::string, db::AnalysisRecord> newest;
    for (db::AnalysisRecord& a : store.load_analyses(r.id)) {
      if (a.init_mode != init_mode || !selected_by(estimators, a.estimator)) continue;
      if (!newest.count(a.estimator)) names.push_back(a.estimator);
      newest[a.estimator] = std::move(a);
    }
    for (const std::string& name : names) {
      const est::RunMetrics m = db::run_metrics_from_rows(newest[name].metrics);
      const double v = metric == SummaryMetric::kMotionRmse ? m.total_error_motion_rmse_deg
                                                            : m.total_error_rmse_deg;
      if (!std::isfinite(v)) continue;
      if (!values.count(name)) order.push_back(name);
      values[name][r.rate_dps].push_back(v);
    }
  }
  std::vector<RateSpread> out;
  for (const std::string& name : order) {
    RateSpread s;
    s.label = name;
    for (const auto& [rate, v] : values[name]) {
      s.rate_dps.push_back(rate);
      double sum = 0.0;
      for (double x : v) sum += x;
      s.mean.push_back(sum / static_cast<double>(v.size()));
      s.min.push_back(*std::min_element(v.begin(), v.end()));
      s.max.push_back(*std::max_element(v.begin(), v.end()));
      s.runs.push_back(static_cast<int>(v.size()));
    }
    out.push_back(std::move(s));
  }
  return out;
}

namespace {

// Estimator × rate: "mean (min–max, n runs)" in each cell.
std::string spread_table(const std::vector<RateSpread>& lines) {
  std::vector<double> rates;
  for (const RateSpread& l : lines) rates.insert(rates.end(), l.rate_dps.begin(), l.rate_dps.end());
  std::sort(rates.begin(), rates.end());
  rates.erase(std::unique(rates.begin(), rates.end()), rates.end());
  std::string t = "<table>\n<thead><tr><th>estimator</th>";
  for (double r : rates) t += "<th>" + html_escape(io::format_shortest(r)) + " °/s</th>";
  t += "</tr></thead>\n<tbody>\n";
  for (const RateSpread& l : lines) {
    t += "<tr><td>" + html_escape(l.label) + "</td>";
    for (double r : rates) {
      const auto at = std::find(l.rate_dps.begin(), l.rate_dps.end(), r);
      if (at == l.rate_dps.end()) {
        t += "<td>–</td>";
        continue;
      }
      const std::size_t i = static_cast<std::size_t>(at - l.rate_dps.begin());
      t += l.runs[i] == 1 ? fmt::format("<td>{:.2f}</td>", l.mean[i])
                          : fmt::format(
                                "<td>{:.2f} <span class=\"note\">({:.2f}–{:.2f}, {} "
                                "runs)</span></td>",
                                l.mean[i], l.min[i], l.max[i], l.runs[i]);
    }
    t += "</tr>\n";
  }
  return t + "</tbody></table>\n";
}

std::string runs_table(const std::vector<db::RunRecord>& runs,
                       const std::vector<std::string>& page_of) {
  std::string t =
      "<table>\n<thead><tr><th>run</th><th>slot</th><th>attempt</th><th>name</th><th>kind</th>"
      "<th>rate [°/s]</th><th>status</th><th>reason</th><th>report</th></tr></thead>\n<tbody>\n";
  for (std::size_t i = 0; i < runs.size(); ++i) {
    const db::RunRecord& r = runs[i];
    t += "<tr><td>" + std::to_string(r.run_number) + "</td><td>" +
         std::to_string(r.campaign_run_number) + "</td><td>" + std::to_string(r.attempt) +
         "</td><td>" + html_escape(r.name) + "</td><td>" + html_escape(db::to_string(r.kind)) +
         "</td><td>" + html_escape(io::format_shortest(r.rate_dps)) + "</td><td>" +
         html_escape(db::to_string(r.status)) + "</td><td>" +
         html_escape(exchange::reason_with_damage(r)) + "</td><td>" +
         (page_of[i].empty() ? std::string("no recording")
                             : "<a href=\"" + html_escape(page_of[i]) + "\">" +
                                   html_escape(run_figure_dir(r)) + "</a>") +
         "</td></tr>\n";
  }
  return t + "</tbody></table>\n";
}

}  // namespace

ReportOutput write_campaign_report(db::Store& store, const db::CampaignRecord& c,
                                   const fs::path& dir, const ReportOptions& options) {
  fs::create_directories(dir / "campaign");
  ReportOutput out;
  out.index = dir / "index.html";
  out.pages.push_back(out.index);
  FigureBatch figures(dir, options);

  PageBuilder page("Report of campaign " + c.name);
  page.section("Campaign");
  page.add(html_key_values({
      {"id", std::to_string(c.id)},
      {"uuid", c.uuid},
      {"name", c.name},
      {"operator", or_dash(c.operator_name)},
      {"notes", or_dash(c.notes)},
      {"status", std::string(db::to_string(c.status)) +
                     (c.status_reason.empty() ? "" : " (" + c.status_reason + ")")},
      {"rig", std::string(db::to_string(c.rig_kind))},
      {"sequence", or_dash(c.sequence_path)},
      {"sequence SHA-256", or_dash(c.sequence_sha256)},
      {"seed", c.seed ? std::to_string(*c.seed) : "-"},
      {"program version", or_dash(c.program_version)},
      {"created / ended", c.created_at + " / " + (c.ended_at ? *c.ended_at : "-")},
  }));

  page.section("Summary: error against rate");
  page.add(
      "<p class=\"note\">Total attitude error RMSE during the motion of the latest attempt of "
      "every rotation slot, grouped by commanded rate: the mean over the repeats, the bars from "
      "the smallest to the largest (docs/estimators.md, Metrics).</p>\n");
  bool any = false;
  std::string row, tables;
  for (const char* mode : {"paper", "aligned"}) {
    const std::vector<RateSpread> lines =
        metric_by_rate(store, c.id, mode, options.estimators, SummaryMetric::kMotionRmse);
    if (lines.empty()) continue;
    any = true;
    const std::string m(mode);
    row += figures.figure(rate_spread_plot(lines, "motion-phase attitude error, init " + m,
                                           "total error RMSE during the motion [deg]"),
                          "campaign", "summary_" + m,
                          "Motion-phase error against the commanded rate, init " + m +
                              " (mean, and the range over the repeats)");
    tables +=
        "<h4>Init " + html_escape(m) + ": RMSE during the motion [°]</h4>\n" + spread_table(lines);
  }
  if (any) {
    page.add(html_figure_row(row) + tables);
  } else {
    page.add("<p>No analysed rotation runs.</p>\n");
  }

  // Run pages first, so the runs table links only pages that exist.
  const std::vector<db::RunRecord> runs = store.runs_of_campaign(c.id);
  std::vector<std::string> page_of(runs.size());
  for (std::size_t i = 0; i < runs.size(); ++i) {
    if (!store.load_recording(runs[i].id)) continue;
    page_of[i] = run_figure_dir(runs[i]) + ".html";
    write_run_page(store, runs[i], dir, page_of[i], "index.html", options, figures, out);
  }
  page.section("Runs");
  page.add(runs_table(runs, page_of));
  page.section("Results");
  page.add(
      "<p class=\"note\">Latest attempt of every run, newest analysis per estimator and init "
      "mode (q_rmse_*: paper Table 5, unscaled).</p>\n" +
      html_table(campaign::campaign_results(store, c.id)));

  page.section("Whole-record RMSE against rate");
  row.clear();
  for (const char* mode : {"paper", "aligned"}) {
    const std::vector<RateSpread> lines =
        metric_by_rate(store, c.id, mode, options.estimators, SummaryMetric::kTotalRmse);
    if (lines.empty()) continue;
    const std::string m(mode);
    row += figures.figure(
        rate_spread_plot(lines, "total attitude error RMSE, init " + m, "total error RMSE [deg]"),
        "campaign", "rmse_rate_" + m,
        "Total attitude error RMSE over the whole record against the table "
        "rate, init " +
            m + " (the paper's Table 5 trend)");
  }
  page.add(row.empty() ? "<p>No analysed rotation runs.</p>\n" : html_figure_row(row));
  io::write_text_file(out.index, page.page());
  figures.render_all(out);
  return out;
}

}  // namespace imurig::report
