#include "rig/campaign/campaign_results.hpp"

#include <map>
#include <utility>

#include "db/metric_rows.hpp"

namespace imurig::campaign {

namespace {

// The latest attempt of each slot.
std::vector<db::RunRecord> latest_attempts(db::Store& store, db::CampaignId campaign) {
  std::map<std::int64_t, db::RunRecord> by_slot;
  for (auto& r : store.runs_of_campaign(campaign)) {
    auto it = by_slot.find(r.campaign_run_number);
    if (it == by_slot.end() || it->second.attempt < r.attempt) by_slot[r.campaign_run_number] = r;
  }
  std::vector<db::RunRecord> out;
  for (auto& [slot, r] : by_slot) out.push_back(std::move(r));
  return out;
}

}  // namespace

io::ResultTable campaign_results(db::Store& store, db::CampaignId campaign) {
  io::ResultTable table({{"run", 0},
                         {"name"},
                         {"rate_dps", 0},
                         {"estimator"},
                         {"init"},
                         {"q_rmse_w", 4},
                         {"q_rmse_x", 4},
                         {"q_rmse_y", 4},
                         {"q_rmse_z", 4},
                         {"total_deg", 3},
                         {"heading_motion_deg", 3},
                         {"inclination_motion_deg", 3},
                         {"total_late_deg", 3},
                         {"settling_s", 1}});
  for (const db::RunRecord& run : latest_attempts(store, campaign)) {
    // The newest analysis of each estimator × init mode (a re-analysis supersedes for display;
    // the older ones stay in the database).
    std::map<std::pair<std::string, std::string>, db::AnalysisRecord> newest;
    for (auto& a : store.load_analyses(run.id)) newest[{a.estimator, a.init_mode}] = std::move(a);
    std::vector<const db::AnalysisRecord*> ordered;
    for (auto& [key, a] : newest) ordered.push_back(&a);
    std::sort(ordered.begin(), ordered.end(),
              [](const auto* a, const auto* b) { return a->id < b->id; });
    for (const db::AnalysisRecord* a : ordered) {
      const est::RunMetrics m = db::run_metrics_from_rows(a->metrics);
      table.add_row({run.campaign_run_number, run.name, run.rate_dps, a->estimator, a->init_mode,
                     m.quat_component_rmse_wxyz(0), m.quat_component_rmse_wxyz(1),
                     m.quat_component_rmse_wxyz(2), m.quat_component_rmse_wxyz(3),
                     io::number_or_missing(m.total_error_rmse_deg),
                     io::number_or_missing(m.heading_error_motion_rmse_deg),
                     io::number_or_missing(m.inclination_error_motion_rmse_deg),
                     io::number_or_missing(m.total_error_late_rmse_deg),
                     m.settling_time_s ? io::Cell(*m.settling_time_s) : io::Cell()});
    }
  }
  return table;
}

io::ResultTable campaign_runs(db::Store& store, db::CampaignId campaign) {
  io::ResultTable table({{"run", 0}, {"name"}, {"attempts", 0}, {"status"}, {"reason"}});
  for (const db::RunRecord& run : latest_attempts(store, campaign)) {
    table.add_row({run.campaign_run_number, run.name, run.attempt,
                   std::string(db::to_string(run.status)), run.exit_reason});
  }
  return table;
}

}  // namespace imurig::campaign
