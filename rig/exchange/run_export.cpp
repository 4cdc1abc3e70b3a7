#include "rig/exchange/run_export.hpp"

#include <fmt/format.h>

#include <cmath>
#include <string>

#include "rig/analysis/pipeline.hpp"
#include "rig/analysis/recorded_samples.hpp"
#include "rig/analysis/run_estimators.hpp"
#include "rig/analysis/stored_run.hpp"
#include "rig/exchange/truth_csv.hpp"
#include "rig/io/float_format.hpp"
#include "rig/io/recording_csv.hpp"
#include "rig/io/result_table.hpp"

namespace imurig::exchange {
namespace {

using io::csv_field;

template <typename T>
nlohmann::json optional_json(const std::optional<T>& v) {
  return v ? nlohmann::json(*v) : nlohmann::json(nullptr);
}

std::string metrics_csv(const std::vector<db::AnalysisRecord>& analyses) {
  std::string out = "analysis,estimator,init_mode,metric,value,unit\n";
  for (const db::AnalysisRecord& a : analyses) {
    for (const db::MetricValue& m : a.metrics) {
      out += std::to_string(a.id) + ',' + csv_field(a.estimator) + ',' + csv_field(a.init_mode) +
             ',' + csv_field(m.name) + ',';
      if (std::isfinite(m.value)) io::append_shortest(out, m.value);  // NaN: empty
      out += ',' + csv_field(m.unit) + '\n';
    }
  }
  return out;
}

std::string file_safe(std::string s) {
  for (char& c : s) {
    const bool ok = (c >= 'a' && c <= 'z') || (c >= 'A' && c <= 'Z') || (c >= '0' && c <= '9') ||
                    c == '-' || c == '_' || c == '.';
    if (!ok) c = '_';
  }
  return s;
}

}  // namespace

nlohmann::json run_metadata_json(const db::RunRecord& run) {
  return {{"id", run.id},
          {"uuid", run.uuid},
          {"run_number", run.run_number},
          {"campaign_run_number", run.campaign_run_number},
          {"attempt", run.attempt},
          {"name", run.name},
          {"kind", std::string(db::to_string(run.kind))},
          {"rate_dps", run.rate_dps},
          {"revolutions", optional_json(run.revolutions)},
          {"record_s", run.record_s},
          {"plan", run.plan},
          {"seed", optional_json(run.seed)},
          {"status", std::string(db::to_string(run.status))},
          {"exit_reason", run.exit_reason},
          {"devices",
           {{"turntable_id", run.devices.turntable_id},
            {"turntable_firmware", run.devices.turntable_firmware},
            {"module_serial", run.devices.module_serial},
            {"module_firmware", run.devices.module_firmware},
            {"sensor_firmware", run.devices.sensor_firmware},
            {"details", run.devices.details}}},
          {"created_at", run.created_at},
          {"started_at", optional_json(run.started_at)},
          {"ended_at", optional_json(run.ended_at)}};
}

RunExport export_run(db::Store& store, const db::RunRecord& run, const std::filesystem::path& dir,
                     const RunExportOptions& options) {
  const std::string who = analysis::describe_run(run);
  RunExport out;
  nlohmann::json j = {{"format", "imurig-run-export"}, {"version", kRunExportVersion}};
  j["run"] = run_metadata_json(run);
  if (const auto c = store.campaign(run.campaign_id)) {
    j["campaign"] = {{"uuid", c->uuid},
                     {"name", c->name},
                     {"rig_kind", std::string(db::to_string(c->rig_kind))}};
  }

  const std::optional<db::RecordingRecord> rec = store.load_recording(run.id);
  module::DecodedRecording decoded;
  if (rec) {
    nlohmann::json r = {{"file_name", rec->file_name},
                        {"source", std::string(db::to_string(rec->source))},
                        {"format_version", rec->format_version},
                        {"size_bytes", rec->size_bytes},
                        {"crc32", fmt::format("{:08x}", rec->crc32)},
                        {"decode_summary", rec->decode_summary},
                        {"stored_at", rec->stored_at},
                        {"pruned", rec->pruned}};
    if (!rec->pruned) {
      try {
        decoded = analysis::decode_stored_recording(*rec, who);
      } catch (const analysis::PipelineError& e) {
        throw std::runtime_error(std::string("export: ") + e.what());
      }
      const bool csv = analysis::is_samples_csv(*rec);
      const std::string raw_name = csv ? "recording.csv" : "recording.bin";
      const std::string_view raw(reinterpret_cast<const char*>(rec->bytes.data()),
                                 rec->bytes.size());
      out.files.push_back(write_export_file(dir, raw_name, raw, false));
      r["exported_as"] = raw_name;
      out.files.push_back(
          write_export_file(dir, "samples.csv", io::format_recording_csv(decoded.imu), true));
      r["samples"] = {{"gyr", decoded.imu.gyr.size()},
                      {"acc", decoded.imu.acc.size()},
                      {"mag", decoded.imu.mag.size()}};
    }
    j["recording"] = r;
  } else {
    j["recording"] = nullptr;
  }

  if (const std::optional<db::TruthRecord> truth = store.load_truth(run.id)) {
    const nlohmann::json meta = {{"method", truth->method},
                                 {"flags", truth->flags},
                                 {"max_deviation_deg", optional_json(truth->max_deviation_deg)},
                                 {"summary", truth->summary}};
    out.files.push_back(
        write_export_file(dir, "truth.csv", format_truth_csv(truth->series, meta), true));
    j["truth"] = {{"id", truth->id},
                  {"method", truth->method},
                  {"flags", truth->flags},
                  {"sample_count", truth->sample_count},
                  {"t_first_ns", optional_json(truth->t_first_ns)},
                  {"t_last_ns", optional_json(truth->t_last_ns)},
                  {"max_rate_dps", truth->max_rate_dps},
                  {"motion_samples", truth->motion_samples},
                  {"has_gyro_bias", truth->has_gyro_bias},
                  {"max_deviation_deg", optional_json(truth->max_deviation_deg)},
                  {"summary", truth->summary},
                  {"program_version", truth->program_version},
                  {"stored_at", truth->stored_at}};
  } else {
    j["truth"] = nullptr;
  }

  nlohmann::json cals = nlohmann::json::array();
  for (const db::CalibrationRecord& c : store.load_calibrations(run.id)) {
    cals.push_back({{"id", c.id},
                    {"kind", c.kind},
                    {"method", c.method},
                    {"value", c.value},
                    {"quality", c.quality},
                    {"status", std::string(db::to_string(c.status))},
                    {"program_version", c.program_version},
                    {"created_at", c.created_at}});
  }
  j["calibrations"] = cals;

  nlohmann::json models = nlohmann::json::array();
  for (const db::NoiseModelRecord& m : store.load_noise_models(run.id)) {
    models.push_back({{"id", m.id},
                      {"sensor", m.sensor},
                      {"method", m.method},
                      {"model", m.model},
                      {"program_version", m.program_version},
                      {"created_at", m.created_at}});
  }
  j["noise_models"] = models;

  const std::vector<db::AnalysisRecord> analyses = store.load_analyses(run.id);
  nlohmann::json ajs = nlohmann::json::array();
  for (const db::AnalysisRecord& a : analyses) {
    nlohmann::json aj = {{"id", a.id},
                         {"truth_id", optional_json(a.truth_id)},
                         {"estimator", a.estimator},
                         {"init_mode", a.init_mode},
                         {"params", a.params},
                         {"params_fingerprint", a.params_fingerprint},
                         {"options", a.options},
                         {"diagnostics", a.diagnostics},
                         {"program_version", a.program_version},
                         {"created_at", a.created_at},
                         {"metrics", a.metrics.size()},
                         {"estimates_file", nullptr}};
    if (a.has_estimates) {
      if (const auto est = store.load_estimates(a.id)) {
        const std::string name = "estimates/" + std::to_string(a.id) + "_" +
                                 file_safe(a.estimator) + "_" + file_safe(a.init_mode) + ".csv";
        out.files.push_back(write_export_file(
            dir, name, io::format_estimates_csv(*est, io::OutputFrame::kNed), true));
        aj["estimates_file"] = name;
      }
    }
    ajs.push_back(aj);
  }
  j["analyses"] = ajs;

  if (options.recompute_estimates) {
    const std::optional<db::TruthRecord> truth = store.load_truth(run.id);
    if (run.kind != db::RunKind::kRotation || !truth || !rec || rec->pruned) {
      throw std::runtime_error(
          "--recompute-estimates: " + who +
          " needs to be a rotation run with a recording and a truth to recompute estimates");
    }
    analysis::PipelineOptions p = options.pipeline;
    p.keep_estimates = true;
    analysis::PipelineResult result;
    try {
      result = analysis::analyse_recording(decoded, truth->series,
                                           analysis::truth_reference_field(truth->summary), p);
    } catch (const analysis::PipelineError& e) {
      throw std::runtime_error("--recompute-estimates: " + who + ": " + e.what());
    }
    nlohmann::json rjs = nlohmann::json::array();
    for (const analysis::EstimatorAnalysis& a : result.analyses) {
      const std::string init(analysis::to_string(a.init));
      const std::string name =
          "estimates/recomputed_" + file_safe(a.estimator) + "_" + file_safe(init) + ".csv";
      out.files.push_back(write_export_file(
          dir, name, io::format_estimates_csv(a.estimates, io::OutputFrame::kNed), true));
      nlohmann::json same = nullptr;
      for (const db::AnalysisRecord& s : analyses) {  // oldest first: the newest match wins
        if (s.estimator == a.estimator && s.init_mode == init &&
            s.params_fingerprint == a.params_fingerprint) {
          same = s.id;
        }
      }
      rjs.push_back({{"file", name},
                     {"estimator", a.estimator},
                     {"init_mode", init},
                     {"params_fingerprint", a.params_fingerprint},
                     {"same_params_as_analysis", same}});
    }
    j["recomputed_estimates"] = rjs;
  }
  out.files.push_back(write_export_file(dir, "metrics.csv", metrics_csv(analyses), true));

  nlohmann::json files = nlohmann::json::array();
  for (const ExportedFile& f : out.files) files.push_back(to_json(f));
  j["files"] = files;
  out.files.push_back(write_export_file(dir, "run.json", j.dump(2) + "\n", false));
  out.run_json = std::move(j);
  return out;
}

}  // namespace imurig::exchange
