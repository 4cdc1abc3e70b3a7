#include "rig/report/campaign_report.hpp"

#include <algorithm>
#include <map>
#include <string>
#include <utility>
#include <vector>

#include "db/metric_rows.hpp"
#include "rig/campaign/campaign_results.hpp"
#include "rig/exchange/damaged_run.hpp"
#include "rig/io/float_format.hpp"
#include "rig/io/gnuplot.hpp"
#include "rig/io/text_file.hpp"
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

std::vector<XyLine> rmse_against_rate(db::Store& store, db::CampaignId campaign,
                                      const std::string& init_mode,
                                      const std::vector<std::string>& estimators) {
  std::vector<XyLine> lines;
  std::vector<std::pair<double, db::RunId>> by_rate;
  for (const db::RunRecord& r : latest_attempts(store.runs_of_campaign(campaign))) {
    if (r.kind == db::RunKind::kRotation) by_rate.emplace_back(r.rate_dps, r.id);
  }
  std::stable_sort(by_rate.begin(), by_rate.end(),
                   [](const auto& a, const auto& b) { return a.first < b.first; });
  for (const auto& [rate, id] : by_rate) {
    std::map<std::string, db::AnalysisRecord> newest;
    std::vector<std::string> order;
    for (db::AnalysisRecord& a : store.load_analyses(id)) {
      if (a.init_mode != init_mode || !selected_by(estimators, a.estimator)) continue;
      if (!newest.count(a.estimator)) order.push_back(a.estimator);
      newest[a.estimator] = std::move(a);
    }
    for (const std::string& name : order) {
      const est::RunMetrics m = db::run_metrics_from_rows(newest[name].metrics);
      auto it = std::find_if(lines.begin(), lines.end(),
                             [&](const XyLine& l) { return l.label == name; });
      if (it == lines.end()) {
        lines.push_back({name, {}, {}});
        it = lines.end() - 1;
      }
      it->x.push_back(rate);
      it->y.push_back(m.total_error_rmse_deg);
    }
  }
  return lines;
}

ReportOutput write_campaign_report(db::Store& store, const db::CampaignRecord& c,
                                   const fs::path& dir, const ReportOptions& options) {
  fs::create_directories(dir / "campaign");
  ReportOutput out;
  out.index = dir / "index.html";
  out.pages.push_back(out.index);

  const std::string title = "Report of campaign " + c.name;
  std::string body = "<h1>" + html_escape(title) + "</h1>\n<h2>Campaign</h2>\n";
  body += html_key_values({
      {"id", std::to_string(c.id)},
      {"uuid", c.uuid},
      {"name", c.name},
      {"operator", or_dash(c.operator_name)},
      {"notes", or_dash(c.notes)},
      {"status", std::string(db::to_string(c.status)) +
                     (c.status_reason.empty() ? "" : " (" + c.status_reason + ")")},
      {"rig", std::string(db::to_string(c.rig_kind))},
      {"sequence", or_dash(c.sequence_path) + ", SHA-256 " + c.sequence_sha256},
      {"seed", c.seed ? std::to_string(*c.seed) : "-"},
      {"program version", or_dash(c.program_version)},
      {"created / ended", c.created_at + " / " + (c.ended_at ? *c.ended_at : "-")},
  });

  // Run pages first, so the runs table links only pages that exist.
  const std::vector<db::RunRecord> runs = store.runs_of_campaign(c.id);
  std::vector<std::string> page_of(runs.size());
  for (std::size_t i = 0; i < runs.size(); ++i) {
    if (!store.load_recording(runs[i].id)) continue;
    page_of[i] = run_figure_dir(runs[i]) + ".html";
    write_run_page(store, runs[i], dir, page_of[i], "index.html", options, out);
  }
  body +=
      "<h2>Runs</h2>\n<table>\n<tr><th>run</th><th>slot</th><th>attempt</th><th>name</th>"
      "<th>kind</th><th>rate [deg/s]</th><th>status</th><th>reason</th><th>report</th></tr>\n";
  for (std::size_t i = 0; i < runs.size(); ++i) {
    const db::RunRecord& r = runs[i];
    body += "<tr><td>" + std::to_string(r.run_number) + "</td><td>" +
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
  body += "</table>\n";
  body +=
      "<h2>Results</h2>\n<p class=\"note\">Latest attempt of every run, newest analysis per "
      "estimator and init mode (q_rmse_*: paper Table 5, unscaled).</p>\n" +
      html_table(campaign::campaign_results(store, c.id));

  body += "<h2>RMSE against rate</h2>\n";
  bool any = false;
  for (const char* mode : {"paper", "aligned"}) {
    const std::vector<XyLine> lines = rmse_against_rate(store, c.id, mode, options.estimators);
    if (lines.empty()) continue;
    any = true;
    const std::string stem = std::string("rmse_rate_") + mode;
    const io::PlotFiles files =
        io::render_plot(rate_plot(lines, std::string("total attitude error RMSE, init ") + mode,
                                  "total error RMSE [deg]"),
                        dir / "campaign" / stem);
    out.files.insert(out.files.end(), {files.data, files.script, files.png, files.svg});
    body += html_figure("campaign/" + stem + "." + std::string(extension(options.format)),
                        std::string("Total attitude error RMSE against the table rate, one line "
                                    "per estimator, init ") +
                            mode);
  }
  if (!any) body += "<p>No analysed rotation runs.</p>\n";
  io::write_text_file(out.index, html_page(title, body));
  return out;
}

}  // namespace imurig::report
