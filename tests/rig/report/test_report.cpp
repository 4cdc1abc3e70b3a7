// `rig report` (rig/report/*): a run report and a campaign report from a real stored run and a
// campaign on the simulated rig: every page and figure file exists, the images are valid PNG and
// SVG with plotted content, every src/href of the pages points at an existing file, text from the
// database is escaped, estimates come from the store or are recomputed to the stored metrics,
// and RUN/CAMPAIGN arguments resolve or fail with the candidates named.
#include <gtest/gtest.h>

#include <filesystem>
#include <memory>
#include <string>
#include <variant>

#include "db/store.hpp"
#include "rig/report/campaign_report.hpp"
#include "rig/report/html.hpp"
#include "rig/report/json_fields.hpp"
#include "rig/report/report_target.hpp"
#include "rig/report/run_data.hpp"
#include "rig/report/run_report.hpp"
#include "tests/rig/campaign/campaign_test_support.hpp"
#include "tests/rig/report/report_test_support.hpp"

namespace imurig::report {
namespace {

namespace fs = std::filesystem;
using testing::links_resolve;
using testing::valid_png;
using testing::valid_svg;

class ReportTest : public ::testing::Test {
 protected:
  void SetUp() override {
    dir_ = testing::test_dir("unit");
    store_ = std::make_unique<db::Store>(dir_ / "rig.db");
  }
  void TearDown() override {
    store_.reset();
    fs::remove_all(dir_);
  }
  fs::path dir_;
  std::unique_ptr<db::Store> store_;
};

std::size_t count_of(const std::string& s, const std::string& what) {
  std::size_t n = 0;
  for (std::size_t at = s.find(what); at != std::string::npos; at = s.find(what, at + 1)) ++n;
  return n;
}

void expect_figures_valid(const ReportOutput& out, std::size_t min_figures) {
  ASSERT_EQ(out.files.size() % 4, 0u);
  EXPECT_GE(out.files.size() / 4, min_figures);
  for (const fs::path& f : out.files) {
    ASSERT_TRUE(fs::is_regular_file(f)) << f;
    if (f.extension() == ".png") {
      EXPECT_TRUE(valid_png(f));
    } else if (f.extension() == ".svg") {
      // A campaign figure of a few rates draws a few short paths; a run figure long lines.
      EXPECT_TRUE(valid_svg(f, f.parent_path().filename() == "campaign" ? 200 : 2000));
    } else {
      EXPECT_GT(fs::file_size(f), 100u) << f;  // .dat and .gp
    }
  }
}

TEST(HtmlTest, EscapesEveryMarkupCharacter) {
  EXPECT_EQ(html_escape(R"(<a href="x">'&'</a>)"),
            "&lt;a href=&quot;x&quot;&gt;&#39;&amp;&#39;&lt;/a&gt;");
  io::ResultTable t({{"n<ame"}, {"v", 2}});
  t.add_row({std::string("<b>"), 1.2345});
  t.add_row({std::string("x&y"), io::Cell()});
  const std::string html = html_table(t);
  EXPECT_NE(html.find("<th>n&lt;ame</th>"), std::string::npos);
  EXPECT_NE(html.find("<td>&lt;b&gt;</td><td>1.23</td>"), std::string::npos) << html;
  EXPECT_NE(html.find("<td>x&amp;y</td>"), std::string::npos);
  EXPECT_EQ(html.find("<b>"), std::string::npos);
}

TEST_F(ReportTest, RunReportWithRecomputedEstimatesHasEveryFigure) {
  const db::RunRecord run = testing::stored_turning_run(*store_, "rate-90", false);
  const ReportOutput out = write_run_report(*store_, run, dir_ / "out", ReportOptions{});
  ASSERT_TRUE(fs::is_regular_file(dir_ / "out" / "index.html"));
  EXPECT_EQ(out.index, dir_ / "out" / "index.html");
  // 5 estimators × 2 modes: yaw and pitch whole and zoomed, error, acc per mode (12) + bias per
  // series (10) + mag circle.
  expect_figures_valid(out, 23);
  EXPECT_TRUE(fs::is_regular_file(out.figure_script));  // one gnuplot run drew them all
  const std::string fig = "run-" + std::to_string(run.run_number);
  for (const char* stem : {"yaw_paper", "yaw_paper_zoom", "pitch_aligned", "pitch_aligned_zoom",
                           "error_paper", "acc_paper", "mag_circle"}) {
    for (const char* ext : {".png", ".svg", ".dat", ".gp"}) {
      EXPECT_TRUE(fs::is_regular_file(dir_ / "out" / fig / (std::string(stem) + ext)))
          << stem << ext;
    }
  }
  EXPECT_TRUE(links_resolve(out.index));
  const std::string html = testing::read_bytes(out.index);
  EXPECT_NE(html.find("<img src=\"" + fig + "/yaw_paper.svg\""), std::string::npos);
  // Recomputed with the stored options: the pipeline is deterministic, the metrics equal.
  EXPECT_NE(html.find("recomputed (metrics equal)"), std::string::npos);
  EXPECT_EQ(html.find("metrics differ"), std::string::npos);
  EXPECT_EQ(html.find("<script"), std::string::npos);
  EXPECT_EQ(html.find("http"), std::string::npos);       // nothing from the network
  EXPECT_EQ(html.find("design.md"), std::string::npos);  // cites only the repository's docs/
  EXPECT_NE(html.find("docs/estimators.md"), std::string::npos);
  // A table of contents linking the numbered sections.
  EXPECT_NE(html.find("<nav class=\"toc\">"), std::string::npos);
  for (const char* id : {"s1-run", "s2-calibration", "s3-analysis-options", "s4-metrics"}) {
    EXPECT_NE(html.find("href=\"#" + std::string(id) + "\""), std::string::npos) << id;
    EXPECT_NE(html.find("id=\"" + std::string(id) + "\""), std::string::npos) << id;
  }
  // Calibrations and options as labelled fields with units, not JSON.
  EXPECT_EQ(html.find("{&quot;"), std::string::npos);
  for (const char* label :
       {"<th>bias [rad/s]</th>", "<th>bias [°/s]</th>", "<th>offset [µT]</th>",
        "<th>radius [µT]</th>", "<th>quality · window [s]</th>", "<th>init window [s]</th>",
        "<th>motion threshold [°/s]</th>", "<th>hard iron · requested</th>"}) {
    EXPECT_NE(html.find(label), std::string::npos) << label;
  }
}

TEST(JsonFieldsTest, LabelsUnitsVectorsAndDegrees) {
  const nlohmann::json j = {{"bias_rad_s", {0.01, -0.02, 0.0}},
                            {"radius_uT", nullptr},
                            {"applied", true},
                            {"hard_iron", {{"offset_uT", {1.5, 2, 3}}}},
                            {"overrides", nlohmann::json::array({{"eskf.acc_sigma", 0.1}})},
                            {"reason", "short arc"}};
  const std::vector<Field> f = json_fields(j);
  ASSERT_EQ(f.size(), 7u);
  EXPECT_EQ(f[0].label, "applied");  // nlohmann orders object keys
  EXPECT_EQ(f[0].value, "yes");
  EXPECT_EQ(f[1].label, "bias [rad/s]");
  EXPECT_EQ(f[1].value, "0.01, -0.02, 0 (x, y, z)");
  EXPECT_EQ(f[2].label, "bias [°/s]");
  EXPECT_EQ(f[2].value, "0.572958, -1.14592, 0 (x, y, z)");
  EXPECT_EQ(f[3].label, "hard iron · offset [µT]");
  EXPECT_EQ(f[3].value, "1.5, 2, 3 (x, y, z)");
  EXPECT_EQ(f[4].label, "overrides");
  EXPECT_EQ(f[4].value, "eskf.acc_sigma = 0.1");
  EXPECT_EQ(f[5].label, "radius [µT]");
  EXPECT_EQ(f[5].value, "not computed");
  EXPECT_EQ(f[6].value, "short arc");
  EXPECT_EQ(label_and_unit("motion_threshold_dps"),
            (std::pair<std::string, std::string>{"motion threshold", "°/s"}));
  EXPECT_EQ(json_fields(nlohmann::json(3.5), "x").front().value, "3.5");
  EXPECT_EQ(json_fields({{"seed", 8601875543100917166ULL}, {"message", ""}})[1].value,
            "8601875543100917166");
  EXPECT_EQ(json_fields({{"seed", 1}, {"message", ""}})[0].value, "–");
}

TEST_F(ReportTest, StoredEstimatesAreUsedAndPngCanBeShown) {
  const db::RunRecord run = testing::stored_turning_run(*store_, "rate-90", true);
  ReportOptions options;
  options.format = ImageFormat::kPng;
  options.estimators = {"eskf"};
  RunDataOptions data_options;
  data_options.estimators = options.estimators;
  const RunReportData d = load_run_report_data(*store_, run, data_options);
  ASSERT_EQ(d.series.size(), 2u);  // eskf paper and aligned
  for (const EstimatorSeries& s : d.series) {
    EXPECT_EQ(s.source, EstimateSource::kStored);
    EXPECT_EQ(s.estimates.size(), analysis::testing::turning_recording().truth.size());
  }
  const ReportOutput out = write_run_report(*store_, run, dir_ / "out", options);
  expect_figures_valid(out, 15);  // yaw, pitch (whole, zoom), error, acc, bias per mode + mag
  const std::string html = testing::read_bytes(out.index);
  EXPECT_NE(html.find("/yaw_paper.png\""), std::string::npos);
  EXPECT_NE(html.find("<td>stored</td>"), std::string::npos);
  EXPECT_EQ(html.find(">dcf<"), std::string::npos);
  EXPECT_TRUE(links_resolve(out.index));
}

TEST_F(ReportTest, StaticRunShowsTheAllanDeviation) {
  const db::RunRecord run = testing::stored_static_run(*store_);
  const ReportOutput out = write_run_report(*store_, run, dir_ / "out", ReportOptions{});
  expect_figures_valid(out, 2);
  const fs::path fig = dir_ / "out" / ("run-" + std::to_string(run.run_number));
  EXPECT_TRUE(valid_svg(fig / "allan_gyr.svg"));
  EXPECT_TRUE(valid_png(fig / "allan_acc.png"));
  EXPECT_FALSE(fs::exists(fig / "yaw_paper.svg"));
  const std::string html = testing::read_bytes(out.index);
  EXPECT_NE(html.find("Noise models"), std::string::npos);
  EXPECT_NE(html.find("allan-"), std::string::npos);  // the stored noise models' method
  EXPECT_TRUE(links_resolve(out.index));
}

TEST_F(ReportTest, TextFromTheDatabaseIsEscaped) {
  const db::RunRecord run = testing::stored_turning_run(*store_, "r<1> & \"q\" 'x'", false);
  ReportOptions options;
  options.estimators = {"dcf"};
  const ReportOutput out = write_run_report(*store_, run, dir_ / "out", options);
  const std::string html = testing::read_bytes(out.index);
  EXPECT_NE(html.find("r&lt;1&gt; &amp; &quot;q&quot; &#39;x&#39;"), std::string::npos);
  EXPECT_EQ(html.find("r<1>"), std::string::npos);
  EXPECT_TRUE(links_resolve(out.index));
}

TEST_F(ReportTest, ReportTargetsResolveAndAmbiguityIsAnError) {
  const db::RunRecord run = testing::stored_turning_run(*store_, "rate-90", false);
  const db::CampaignRecord c = *store_->campaign(run.campaign_id);
  const auto as_run = resolve_report_target(*store_, std::to_string(run.run_number));
  ASSERT_TRUE(std::holds_alternative<db::RunRecord>(as_run));
  EXPECT_EQ(std::get<db::RunRecord>(as_run).id, run.id);
  EXPECT_EQ(std::get<db::RunRecord>(resolve_report_target(*store_, "last")).id, run.id);
  const auto by_id = resolve_report_target(*store_, "campaign:" + std::to_string(c.id));
  ASSERT_TRUE(std::holds_alternative<db::CampaignRecord>(by_id));
  EXPECT_EQ(std::get<db::CampaignRecord>(by_id).id, c.id);
  const auto by_name = resolve_report_target(*store_, c.name);
  ASSERT_TRUE(std::holds_alternative<db::CampaignRecord>(by_name));
  EXPECT_EQ(std::get<db::CampaignRecord>(by_name).id, c.id);
  EXPECT_EQ(std::get<db::CampaignRecord>(resolve_report_target(*store_, "campaign:" + c.name)).id,
            c.id);

  auto error_of = [&](const std::string& spec) {
    try {
      resolve_report_target(*store_, spec);
    } catch (const std::exception& e) {
      return std::string(e.what());
    }
    return std::string("(no error)");
  };
  EXPECT_NE(error_of("campaign:999").find("no campaign"), std::string::npos);
  EXPECT_NE(error_of("nothing-of-that-name").find("no campaign"), std::string::npos);
  // A second campaign of the same name: the name is ambiguous, both ids are listed.
  const db::RunRecord again = testing::stored_turning_run(*store_, "rate-90", false);
  const std::string e = error_of(c.name);
  EXPECT_NE(e.find("ambiguous"), std::string::npos) << e;
  EXPECT_NE(e.find("campaign " + std::to_string(c.id)), std::string::npos) << e;
  EXPECT_NE(e.find("campaign " + std::to_string(again.campaign_id)), std::string::npos) << e;

  // A campaign named like a run number: the bare argument names both, campaign:<id> settles it.
  db::NewCampaign named;
  named.name = std::to_string(run.run_number);
  named.program_version = "imurig test";
  const db::CreatedCampaign third = store_->create_campaign(named, {});
  const std::string both = error_of(named.name);
  EXPECT_NE(both.find("names both run " + std::to_string(run.run_number)), std::string::npos)
      << both;
  EXPECT_NE(both.find("campaign:" + std::to_string(third.id)), std::string::npos) << both;
  EXPECT_EQ(std::get<db::CampaignRecord>(
                resolve_report_target(*store_, "campaign:" + std::to_string(third.id)))
                .id,
            third.id);
}

TEST(CampaignReportTest, CampaignPageLinksEveryRunAndPlotsRmseAgainstRate) {
  const std::string text = R"(format = 1
name = "two <short> & rates"
[defaults]
record_length_s = 40
rest_before_s = 10
[[runs]]
name = "a-90"
rate_dps = 90
revolutions = 2
[[runs]]
name = "b-180"
rate_dps = 180
revolutions = 4
)";
  campaign::testing::CampaignRun c = campaign::testing::run_sim_campaign("report_two", text);
  db::Store& store = *c.store;
  const std::vector<db::CampaignRecord> campaigns = store.campaigns();
  ASSERT_EQ(campaigns.size(), 1u);
  const fs::path dir = testing::test_dir("campaign");
  ReportOptions options;
  options.estimators = {"eskf", "pcf"};
  const ReportOutput out = write_campaign_report(store, campaigns.front(), dir, options);
  EXPECT_EQ(out.pages.size(), 3u);  // index + two run pages
  for (const fs::path& p : out.pages) {
    EXPECT_TRUE(links_resolve(p)) << p;
  }
  // Summary and whole-record RMSE per mode; per run page 2 × (yaw, pitch, zooms, error, acc,
  // 2 bias) + mag circle. All of them drawn by one gnuplot run from one script.
  expect_figures_valid(out, 4 + 2 * 17);
  EXPECT_TRUE(valid_svg(dir / "campaign" / "summary_paper.svg", 200));
  EXPECT_TRUE(valid_svg(dir / "campaign" / "rmse_rate_paper.svg", 200));
  EXPECT_EQ(out.figure_script, dir / "figures.gp");
  const std::string batch = testing::read_bytes(out.figure_script);
  EXPECT_EQ(count_of(batch, "\nload '"), 4u + 2u * 17u);
  const std::string summary = testing::read_bytes(out.index);
  EXPECT_NE(summary.find("Summary: error against rate"), std::string::npos);
  EXPECT_NE(summary.find("<img src=\"campaign/summary_paper.svg\""), std::string::npos);
  const std::string html = testing::read_bytes(out.index);
  EXPECT_NE(html.find("two &lt;short&gt; &amp; rates"), std::string::npos);
  for (const db::RunRecord& r : store.runs_of_campaign(campaigns.front().id)) {
    EXPECT_NE(html.find("href=\"run-" + std::to_string(r.run_number) + ".html\""),
              std::string::npos);
  }
  for (const SummaryMetric metric : {SummaryMetric::kMotionRmse, SummaryMetric::kTotalRmse}) {
    const std::vector<RateSpread> lines =
        metric_by_rate(store, campaigns.front().id, "paper", options.estimators, metric);
    ASSERT_EQ(lines.size(), 2u);
    for (const RateSpread& l : lines) {
      EXPECT_EQ(l.rate_dps, (std::vector<double>{90.0, 180.0})) << l.label;
      EXPECT_EQ(l.runs, (std::vector<int>{1, 1})) << l.label;
      for (std::size_t i = 0; i < l.mean.size(); ++i) {
        EXPECT_TRUE(std::isfinite(l.mean[i]) && l.mean[i] > 0.0) << l.label;
        EXPECT_EQ(l.min[i], l.mean[i]);  // one run per rate: no spread
        EXPECT_EQ(l.max[i], l.mean[i]);
      }
    }
  }
  fs::remove_all(dir);
}

}  // namespace
}  // namespace imurig::report
