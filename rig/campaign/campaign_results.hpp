// The results table of a campaign: runs × estimators with the paper's metrics (Table 5: RMSE of
// each quaternion component) and ours (total, heading and inclination error during the motion,
// the late window, settling). What `rig run` prints at the end and `rig status` on request.
#pragma once

#include "db/store.hpp"
#include "rig/io/result_table.hpp"

namespace imurig::campaign {

/// One row per analysis of the latest attempt of every run slot, in run then estimator order
/// (the newest analysis of each estimator × init mode).
io::ResultTable campaign_results(db::Store& store, db::CampaignId campaign);

/// Run slots of a campaign: number, name, attempts, status of the latest attempt, reason.
io::ResultTable campaign_runs(db::Store& store, db::CampaignId campaign);

}  // namespace imurig::campaign
