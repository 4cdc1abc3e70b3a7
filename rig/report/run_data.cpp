#include "rig/report/run_data.hpp"

#include <algorithm>
#include <map>
#include <stdexcept>
#include <utility>

#include "db/metric_rows.hpp"
#include "rig/analysis/recorded_samples.hpp"
#include "rig/analysis/run_estimators.hpp"
#include "rig/analysis/stored_run.hpp"

namespace imurig::report {
namespace {

template <typename T>
void read_number(const nlohmann::json& j, const char* key, T& out) {
  if (j.is_object() && j.contains(key) && j[key].is_number()) out = j[key].get<T>();
}

}  // namespace

std::string_view to_string(EstimateSource source) {
  return source == EstimateSource::kStored ? "stored" : "recomputed";
}

module::DecodedRecording decode_stored_recording(const db::RecordingRecord& recording,
                                                 const std::string& who) {
  // The pipeline's own decode, so module files and imported samples CSVs report alike.
  return analysis::decode_stored_recording(recording, who);
}

analysis::PipelineOptions pipeline_options_from_stored(const nlohmann::json& o) {
  analysis::PipelineOptions p;
  if (!o.is_object()) return p;
  read_number(o, "init_window_s", p.init_window_s);
  read_number(o, "motion_threshold_dps", p.motion_threshold_dps);
  read_number(o, "min_motion_s", p.min_motion_s);
  read_number(o, "rest_margin_s", p.rest_margin_s);
  if (o.contains("hard_iron") && o["hard_iron"].is_object() &&
      o["hard_iron"].contains("requested") && o["hard_iron"]["requested"].is_boolean()) {
    p.hard_iron = o["hard_iron"]["requested"].get<bool>();
  }
  if (o.contains("metrics")) {
    read_number(o["metrics"], "late_window_start_s", p.metrics.late_window_start_s);
    read_number(o["metrics"], "settling_threshold_deg", p.metrics.settling_threshold_deg);
    read_number(o["metrics"], "motion_rate_threshold_rad_s", p.metrics.motion_rate_threshold_rad_s);
  }
  // Only a b0 the user gave is an input; a truth or rest b0 is found again from the same data.
  if (o.value("b0_source", std::string()) == "given" && o.contains("b0_world_uT") &&
      o["b0_world_uT"].is_array() && o["b0_world_uT"].size() == 3) {
    const nlohmann::json& b = o["b0_world_uT"];
    p.b0_world_uT = Vec3(b[0].get<double>(), b[1].get<double>(), b[2].get<double>());
  }
  if (o.contains("overrides") && o["overrides"].is_array()) {
    for (const nlohmann::json& kv : o["overrides"]) {
      if (kv.is_array() && kv.size() == 2 && kv[0].is_string() && kv[1].is_string()) {
        p.overrides.emplace_back(kv[0].get<std::string>(), kv[1].get<std::string>());
      }
    }
  }
  return p;
}

RunReportData load_run_report_data(db::Store& store, const db::RunRecord& run,
                                   const RunDataOptions& options) {
  RunReportData d;
  d.run = run;
  const std::string who = analysis::describe_run(run);
  d.campaign = store.campaign(run.campaign_id);
  d.recording = store.load_recording(run.id);
  if (run.kind != db::RunKind::kStatic) d.truth = store.load_truth(run.id);
  d.calibrations = store.load_calibrations(run.id);
  d.analyses = store.load_analyses(run.id);
  d.noise_models = store.load_noise_models(run.id);

  if (!d.recording) {
    d.notes.push_back("no recording stored: plots of the samples are not available");
  } else if (d.recording->pruned) {
    d.notes.push_back("the recording's bytes were pruned: plots of the samples are not available");
  } else {
    d.decoded = decode_stored_recording(*d.recording, who);
  }
  if (d.recording) d.recording->bytes = {};

  if (run.kind == db::RunKind::kStatic) {
    if (d.decoded) {
      analysis::PipelineOptions p;
      p.threads = options.threads;
      d.allan = analysis::analyse_static_recording(*d.decoded, p);
      d.notes.push_back("Allan deviation recomputed from the stored recording (default options)");
    }
    return d;
  }

  // Newest analysis per estimator × init mode (load_analyses is oldest first).
  std::map<std::pair<std::string, std::string>, std::size_t> newest;
  for (std::size_t i = 0; i < d.analyses.size(); ++i) {
    if (!selected_by(options.estimators, d.analyses[i].estimator)) continue;
    newest[{d.analyses[i].estimator, d.analyses[i].init_mode}] = i;
  }
  // Keep the pipeline's order (registry order, paper before aligned) by sorting on analysis id.
  std::vector<std::size_t> picked;
  for (const auto& [key, index] : newest) picked.push_back(index);
  std::sort(picked.begin(), picked.end());

  std::vector<std::size_t> missing;
  for (std::size_t index : picked) {
    EstimatorSeries s;
    s.analysis = d.analyses[index];
    s.stored_metrics = db::run_metrics_from_rows(s.analysis.metrics);
    if (s.analysis.has_estimates) {
      if (auto e = store.load_estimates(s.analysis.id)) s.estimates = std::move(*e);
    }
    if (s.estimates.empty()) missing.push_back(d.series.size());
    d.series.push_back(std::move(s));
  }
  if (d.series.empty()) d.notes.push_back("no analyses stored for the estimators asked for");
  if (missing.empty()) return d;
  if (!d.decoded || !d.truth) {
    d.notes.push_back(
        std::string("per-sample estimates are not stored and cannot be recomputed (") +
        (d.decoded ? "no truth" : "no recording") + ")");
    return d;
  }

  // Recompute the missing series, grouped by the options they were analysed with.
  std::map<std::string, std::vector<std::size_t>> by_options;
  for (std::size_t i : missing) by_options[d.series[i].analysis.options.dump()].push_back(i);
  for (const auto& [text, members] : by_options) {
    analysis::PipelineOptions p =
        pipeline_options_from_stored(d.series[members.front()].analysis.options);
    p.keep_estimates = true;
    p.threads = options.threads;
    for (std::size_t i : members) {
      const std::string& name = d.series[i].analysis.estimator;
      if (std::find(p.estimators.begin(), p.estimators.end(), name) == p.estimators.end()) {
        p.estimators.push_back(name);
      }
      const est::InitMode mode = analysis::parse_init_mode(d.series[i].analysis.init_mode);
      if (std::find(p.init_modes.begin(), p.init_modes.end(), mode) == p.init_modes.end()) {
        p.init_modes.push_back(mode);
      }
    }
    analysis::PipelineResult r = analysis::analyse_recording(
        *d.decoded, d.truth->series, analysis::truth_reference_field(d.truth->summary), p);
    for (std::size_t i : members) {
      EstimatorSeries& s = d.series[i];
      for (analysis::EstimatorAnalysis& a : r.analyses) {
        if (a.estimator != s.analysis.estimator ||
            analysis::to_string(a.init) != s.analysis.init_mode || a.estimates.empty()) {
          continue;
        }
        s.recomputed_matches =
            a.metrics.total_error_rmse_deg == s.stored_metrics.total_error_rmse_deg &&
            a.metrics.quat_component_rmse_wxyz == s.stored_metrics.quat_component_rmse_wxyz;
        s.estimates = std::move(a.estimates);
        s.source = EstimateSource::kRecomputed;
      }
    }
  }
  d.notes.push_back(
      "per-sample estimates not stored were recomputed from the stored recording with the "
      "pipeline options of their analyses (analyse_recording, keep_estimates)");
  return d;
}

}  // namespace imurig::report
