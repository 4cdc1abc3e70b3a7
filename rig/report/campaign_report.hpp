// The report of a campaign (`rig report CAMPAIGN`): the campaign's metadata, its runs (every
// attempt, linked to its run page), the results table (rig/campaign/campaign_results.hpp), the
// total-error RMSE against the table rate across the campaign (one line per estimator, one plot
// per init mode) and one page per run with a recording (run_report.hpp: run-<N>.html).
#pragma once

#include <filesystem>

#include "db/store.hpp"
#include "rig/report/report_options.hpp"
#include "rig/report/run_plots.hpp"

namespace imurig::report {

/// Total-error RMSE [deg] against rate of the latest attempt of every rotation slot, newest
/// analysis per estimator × init mode; one line per estimator for `init_mode`, points by rate.
std::vector<XyLine> rmse_against_rate(db::Store& store, db::CampaignId campaign,
                                      const std::string& init_mode,
                                      const std::vector<std::string>& estimators);

/// dir/index.html, dir/campaign/ (figures), dir/run-<N>.html and dir/run-<N>/ per run.
ReportOutput write_campaign_report(db::Store& store, const db::CampaignRecord& campaign,
                                   const std::filesystem::path& dir, const ReportOptions& options);

}  // namespace imurig::report
