// imurig.Database: a results database (`rig run`, `rig import`, `rig analyze`) opened read-only,
// its campaigns, runs and analyses as dicts and its recordings, truths and per-sample estimates as
// numpy arrays.
#include <memory>

#include <pybind11/stl.h>

#include "db/store.hpp"
#include "python/bindings.hpp"
#include "python/numpy_arrays.hpp"
#include "rig/analysis/recorded_samples.hpp"

namespace imurig::python {

namespace {

py::dict campaign_dict(const db::CampaignRecord& c) {
  py::dict d;
  d["id"] = c.id;
  d["uuid"] = c.uuid;
  d["name"] = c.name;
  d["operator"] = c.operator_name;
  d["rig_kind"] = std::string(db::to_string(c.rig_kind));
  d["sequence_path"] = c.sequence_path;
  d["status"] = std::string(db::to_string(c.status));
  d["program_version"] = c.program_version;
  d["created_at"] = c.created_at;
  d["ended_at"] = c.ended_at;
  return d;
}

py::dict run_dict(const db::RunRecord& r) {
  py::dict d;
  d["id"] = r.id;
  d["uuid"] = r.uuid;
  d["run_number"] = r.run_number;
  d["campaign_id"] = r.campaign_id;
  d["slot"] = r.campaign_run_number;
  d["attempt"] = r.attempt;
  d["name"] = r.name;
  d["kind"] = std::string(db::to_string(r.kind));
  d["rate_dps"] = r.rate_dps;
  d["revolutions"] = r.revolutions;
  d["record_s"] = r.record_s;
  d["status"] = std::string(db::to_string(r.status));
  d["exit_reason"] = r.exit_reason;
  d["module_serial"] = r.devices.module_serial;
  d["module_firmware"] = r.devices.module_firmware;
  d["turntable_id"] = r.devices.turntable_id;
  d["started_at"] = r.started_at;
  d["ended_at"] = r.ended_at;
  return d;
}

py::dict analysis_dict(const db::AnalysisRecord& a) {
  py::dict d;
  d["id"] = a.id;
  d["run_id"] = a.run_id;
  d["estimator"] = a.estimator;
  d["init"] = a.init_mode;
  d["params"] = json_value(a.params.dump());
  d["options"] = json_value(a.options.dump());
  d["diagnostics"] = json_value(a.diagnostics.dump());
  d["program_version"] = a.program_version;
  py::dict metrics;
  for (const db::MetricValue& m : a.metrics) metrics[m.name.c_str()] = m.value;
  d["metrics"] = metrics;
  d["has_estimates"] = a.has_estimates;
  return d;
}

py::dict truth_dict(const db::TruthRecord& t) {
  const std::size_t n = t.series.size();
  py::array_t<double> t_s = new_array(n), q = new_array(n, 4), rate = new_array(n);
  py::array_t<bool> moving(static_cast<py::ssize_t>(n));
  auto tw = t_s.mutable_unchecked<1>();
  auto qw = q.mutable_unchecked<2>();
  auto rw = rate.mutable_unchecked<1>();
  auto mw = moving.mutable_unchecked<1>();
  for (std::size_t i = 0; i < n; ++i) {
    const auto k = static_cast<py::ssize_t>(i);
    const est::TruthSample& s = t.series[i];
    tw(k) = seconds_of(s.t_ns);
    qw(k, 0) = s.q_wb.w();
    qw(k, 1) = s.q_wb.x();
    qw(k, 2) = s.q_wb.y();
    qw(k, 3) = s.q_wb.z();
    rw(k) = s.table_rate_rad_s;
    mw(k) = s.in_motion;
  }
  py::dict d;
  d["method"] = t.method;
  d["t_s"] = t_s;
  d["q_wb"] = q;
  d["rate_rad_s"] = rate;
  d["moving"] = moving;
  return d;
}

class ResultsDatabase {
 public:
  explicit ResultsDatabase(const std::string& path)
      : store_(std::make_unique<db::Store>(path, read_only())), path_(path) {}

  py::list campaigns() {
    py::list out;
    for (const db::CampaignRecord& c : store_->campaigns()) out.append(campaign_dict(c));
    return out;
  }

  py::list runs(db::CampaignId campaign) {
    if (!store_->campaign(campaign))
      throw py::key_error(path_ + ": no campaign " + std::to_string(campaign));
    py::list out;
    for (const db::RunRecord& r : store_->runs_of_campaign(campaign)) out.append(run_dict(r));
    return out;
  }

  py::list analyses(db::RunId run) {
    py::list out;
    for (const db::AnalysisRecord& a : store_->load_analyses(existing_run(run).id)) {
      out.append(analysis_dict(a));
    }
    return out;
  }

  py::dict estimates(db::AnalysisId analysis) {
    const auto series = store_->load_estimates(analysis);
    if (!series) {
      throw py::key_error(path_ + ": analysis " + std::to_string(analysis) +
                          " has no stored estimates (or does not exist)");
    }
    return estimates_to_dict(*series);
  }

  py::dict recording(db::RunId run) {
    const auto rec = store_->load_recording(existing_run(run).id);
    if (!rec) throw py::key_error(path_ + ": run " + std::to_string(run) + " has no recording");
    const module::DecodedRecording decoded =
        analysis::decode_stored_recording(*rec, path_ + ": run " + std::to_string(run));
    return recording_to_dict(decoded.imu);
  }

  py::dict truth(db::RunId run) {
    const auto t = store_->load_truth(existing_run(run).id);
    if (!t) throw py::key_error(path_ + ": run " + std::to_string(run) + " has no truth");
    return truth_dict(*t);
  }

 private:
  static db::StoreOptions read_only() {
    db::StoreOptions o;
    o.open.read_only = true;
    return o;
  }

  db::RunRecord existing_run(db::RunId run) {
    auto r = store_->run(run);
    if (!r) throw py::key_error(path_ + ": no run " + std::to_string(run));
    return *r;
  }

  std::unique_ptr<db::Store> store_;
  std::string path_;
};

}  // namespace

void bind_database(py::module_& m) {
  py::class_<ResultsDatabase>(
      m, "Database", "A results database, read-only (rig run / import / analyze write it).")
      .def(py::init<const std::string&>(), py::arg("path"))
      .def("campaigns", &ResultsDatabase::campaigns, "Every campaign, as dicts.")
      .def("runs", &ResultsDatabase::runs, py::arg("campaign_id"), "The runs of a campaign.")
      .def("analyses", &ResultsDatabase::analyses, py::arg("run_id"),
           "The analyses of a run (estimator × init) with their metrics.")
      .def("estimates", &ResultsDatabase::estimates, py::arg("analysis_id"),
           "An analysis's per-sample estimates: t_s, t_ns, q_wb (w, x, y, z), gyro_bias, flags.")
      .def("recording", &ResultsDatabase::recording, py::arg("run_id"),
           "A run's decoded recording: gyr_t_s, gyr, acc_t_s, acc, mag_t_s, mag.")
      .def("truth", &ResultsDatabase::truth, py::arg("run_id"),
           "A run's truth: t_s, q_wb, rate_rad_s, moving.");
}

}  // namespace imurig::python
