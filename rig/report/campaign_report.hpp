// The report of a campaign (`rig report CAMPAIGN`): the campaign's metadata, the summary (each
// estimator's motion-phase error against the commanded rate with the spread over the repeats,
// as a figure and a table), its runs (every attempt, linked to its run page), the results table
// (rig/campaign/campaign_results.hpp), the whole-record RMSE against rate and one page per run
// with a recording (run_report.hpp: run-<N>.html). Every figure of the report, the run pages'
// too, is rendered by one gnuplot run.
#pragma once

#include <filesystem>
#include <string>
#include <vector>

#include "db/store.hpp"
#include "rig/report/report_options.hpp"
#include "rig/report/run_plots.hpp"

namespace imurig::report {

/// Which error of an analysis the summary shows.
enum class SummaryMetric {
  kMotionRmse,  // total attitude error RMSE during the motion (deg)
  kTotalRmse,   // total attitude error RMSE over the whole record (deg)
};

/// `metric` of the latest attempt of every rotation slot (newest analysis per estimator ×
/// init mode) grouped by commanded rate: mean, smallest and largest over the slots at each
/// rate, one line per estimator in the order first seen, rates ascending. Non-finite values
/// are left out.
std::vector<RateSpread> metric_by_rate(db::Store& store, db::CampaignId campaign,
                                       const std::string& init_mode,
                                       const std::vector<std::string>& estimators,
                                       SummaryMetric metric);

/// dir/index.html, dir/campaign/ (figures), dir/run-<N>.html and dir/run-<N>/ per run.
ReportOutput write_campaign_report(db::Store& store, const db::CampaignRecord& campaign,
                                   const std::filesystem::path& dir, const ReportOptions& options);

}  // namespace imurig::report
