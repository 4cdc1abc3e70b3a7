#include "rig/campaign/campaign_engine.hpp"

#include <algorithm>
#include <chrono>
#include <cmath>

#include <fmt/format.h>

#include "db/crash_point.hpp"
#include "estimators/registry.hpp"
#include "rig/campaign/capture_log.hpp"
#include "rig/sim/normal.hpp"
#include "sequences/sequence_parser.hpp"
#include "sequences/sequence_validator.hpp"
#include "sequences/timeline.hpp"

namespace imurig::campaign {

namespace {

using db::RunStatus;

double since(std::chrono::steady_clock::time_point t0) {
  return std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
}

nlohmann::json phases_json(const seq::Run& run) {
  nlohmann::json phases = nlohmann::json::array();
  for (const seq::Phase& p : run.phases) {
    phases.push_back({{"kind", seq::kind_name(p.kind)},
                      {"describe", seq::describe(p)},
                      {"duration_s", p.duration_s},
                      {"rate_dps", p.rate_dps},
                      {"revolutions", p.revolutions}});
  }
  return phases;
}

nlohmann::json policy_json(const seq::FailurePolicy& p) {
  return {{"action", seq::to_string(p.action)},
          {"retries", p.retries},
          {"when_exhausted", seq::to_string(p.when_exhausted)}};
}

std::string fault_reason(const RunFault& f) {
  return fmt::format("{} ({}): {}", to_string(f.stage), to_string(f.kind), f.message);
}

}  // namespace

std::vector<db::NewRun> planned_runs(const seq::Campaign& campaign,
                                     std::optional<std::uint64_t> seed) {
  std::vector<db::NewRun> runs;
  for (std::size_t i = 0; i < campaign.runs.size(); ++i) {
    const seq::Run& r = campaign.runs[i];
    const seq::RunTiming timing = seq::build_run_timing(campaign, i);
    db::NewRun n;
    n.name = r.name;
    n.kind = r.is_static() ? db::RunKind::kStatic : db::RunKind::kRotation;
    double revolutions = 0.0;
    for (const seq::Phase& p : r.phases) {
      if (p.is_rotation() && std::abs(p.rate_dps) > std::abs(n.rate_dps)) {
        n.rate_dps = std::abs(p.rate_dps);
      }
      if (p.kind == seq::Phase::Kind::kRotateRevolutions) revolutions += p.revolutions;
    }
    if (revolutions > 0.0) n.revolutions = revolutions;
    n.record_s = timing.record_s;
    n.plan = {{"phases", phases_json(r)}, {"record_s", timing.record_s}};
    if (seed) n.seed = sim::derive_seed(*seed, 1000 + i);
    runs.push_back(std::move(n));
  }
  return runs;
}

CampaignEngine::CampaignEngine(rig::EventLoop& loop, rig::Turntable& table,
                               rig::module::ModuleClient& module, db::Store& store,
                               EngineConfig config)
    : loop_(loop),
      table_(table),
      module_(module),
      store_(store),
      config_(std::move(config)),
      store_log_(store) {
  subscribers_.push_back(&store_log_);
  if (config_.truth.program_version.empty())
    config_.truth.program_version = config_.program_version;
  config_.analysis.pipeline.program_version = config_.program_version;
}

void CampaignEngine::emit(EngineEvent event) {
  event.rig_time_s = rig::seconds_since_start(rig::RigClock::now());
  for (EngineSubscriber* s : subscribers_) s->on_event(event);
}

void CampaignEngine::note_link_recovery(const db::RunRecord& run,
                                        const rig::module::ClientStats& before) {
  const rig::module::ClientStats& after = module_.stats();
  const std::uint64_t retries = after.retries - before.retries;
  const std::uint64_t rejected = after.frames_rejected - before.frames_rejected;
  if (retries == 0 && rejected == 0) return;
  EngineEvent e = event_for(EngineEvent::Kind::kRecovered, &run);
  e.reason = fmt::format("module link: {} request retries, {} damaged frames", retries, rejected);
  e.detail = {{"link", "module"}, {"retries", retries}, {"frames_rejected", rejected}};
  emit(e);
}

EngineEvent CampaignEngine::event_for(EngineEvent::Kind kind, const db::RunRecord* run) const {
  EngineEvent e;
  e.kind = kind;
  e.campaign_uuid = campaign_record_.uuid;
  e.campaign_id = campaign_record_.id;
  if (run != nullptr) {
    e.run_id = run->id;
    e.campaign_run_number = run->campaign_run_number;
    e.attempt = static_cast<int>(run->attempt);
    e.run_name = run->name;
  }
  return e;
}

void CampaignEngine::check_devices() {
  // Both devices must answer as what they are before anything moves: a module on the
  // turntable's port (or nothing at all) fails here with the port named.
  auto stage = table_.identify();
  if (!stage) throw EngineError("turntable: " + stage.error().message);
  auto module = module_.identify();
  if (!module) throw EngineError("module: " + module.error().message);
  const auto& s = stage.value();
  const auto& m = module.value();
  devices_.turntable_id = s.device_id + (s.serial.empty() ? "" : "/" + s.serial);
  devices_.turntable_firmware = s.firmware;
  std::string serial;
  for (auto b : m.module_id) serial += fmt::format("{:02x}", b);
  devices_.module_serial = serial;
  devices_.module_firmware =
      fmt::format("{}.{}.{}", m.firmware.major, m.firmware.minor, m.firmware.patch);
  devices_.sensor_firmware =
      fmt::format("sw {:04x} bl {:02x}", m.sensor.sw_revision, m.sensor.bootloader_version);
  devices_.details = {{"turntable_port", s.port},
                      {"module_port", module_.port()},
                      {"degrees_per_microstep", s.degrees_per_microstep},
                      {"storage_free_bytes", m.storage_free_bytes}};
}

CampaignOutcome CampaignEngine::run(const seq::Campaign& campaign, const std::string& sequence_text,
                                    const std::string& sequence_path) {
  check_devices();
  // The device's own limits decide, before anything moves.
  seq::ValidationOptions vo;
  if (auto limits = table_.limits()) {
    vo.stage = seq::StageLimits{limits.value().max_rate_dps, limits.value().max_accel_dps2};
  }
  const seq::ValidationReport report = seq::validate(campaign, vo);
  if (!report.ok()) {
    std::string msg = "the sequence does not validate against the rig:";
    for (const auto& f : report.findings) {
      if (f.severity == seq::Severity::kError) msg += "\n  " + seq::to_string(f);
    }
    throw EngineError(msg);
  }
  db::NewCampaign nc;
  nc.name = campaign.metadata.name;
  nc.operator_name = campaign.metadata.operator_name;
  nc.notes = campaign.metadata.notes;
  nc.rig_kind = config_.rig_kind;
  nc.sequence_path = sequence_path;
  nc.sequence_text = sequence_text;
  nc.failure_policy = policy_json(campaign.on_failure);
  nc.rig_config = config_.rig_config;
  nc.seed = config_.seed;
  nc.program_version = config_.program_version;
  nc.id_seed = config_.seed;
  const auto created = store_.create_campaign(nc, planned_runs(campaign, config_.seed));
  return run_stored(created.id, campaign);
}

void CampaignEngine::retry_run_the_policy_stopped_at(const db::CampaignRecord& record) {
  // A campaign the failure policy stopped (an older program marked it failed) ends at a failed
  // run; resuming it is the operator's request to try that run again,
  // so it gets a new attempt instead of meeting the same policy at once.
  if (record.status != db::CampaignStatus::kStopped &&
      record.status != db::CampaignStatus::kFailed) {
    return;
  }
  const auto next = store_.first_incomplete_run(record.id);
  if (next && next->status == RunStatus::kFailed) store_.add_attempt(next->id);
}

CampaignOutcome CampaignEngine::resume(db::CampaignId id) {
  const auto record = store_.campaign(id);
  if (!record) throw EngineError(fmt::format("no campaign {} in the database", id));
  if (record->status == db::CampaignStatus::kComplete) {
    throw EngineError(
        fmt::format("campaign {} ({}) is already complete", record->uuid, record->name));
  }
  if (record->rig_kind == db::RigKind::kImport) {
    throw EngineError(
        fmt::format("campaign {} ({}) holds imported runs (rig import), not a sequence to resume",
                    record->uuid, record->name));
  }
  const seq::Campaign campaign =
      seq::parse_campaign_string(record->sequence_text, record->sequence_path);
  check_devices();
  if (record->status != db::CampaignStatus::kRunning) {
    store_.set_campaign_status(id, db::CampaignStatus::kRunning, "resumed");
  }
  retry_run_the_policy_stopped_at(*record);
  return run_stored(id, campaign);
}

CampaignOutcome CampaignEngine::run_stored(db::CampaignId id, const seq::Campaign& campaign) {
  campaign_record_ = *store_.campaign(id);
  CampaignOutcome out;
  out.campaign = id;
  out.uuid = campaign_record_.uuid;
  {
    EngineEvent e = event_for(EngineEvent::Kind::kCampaignStart, nullptr);
    e.detail = {{"name", campaign.metadata.name},
                {"runs", campaign.runs.size()},
                {"eta_s", seq::build_timeline(campaign).total_s}};
    emit(e);
  }
  const seq::FailurePolicy& policy = campaign.on_failure;
  times_ = {};
  auto finish = [&](db::CampaignStatus status, const std::string& reason) {
    out.times = times_;
    store_.set_campaign_status(id, status, reason);
    out.status = status;
    out.reason = reason;
    EngineEvent e = event_for(EngineEvent::Kind::kCampaignEnd, nullptr);
    e.status = std::string(db::to_string(status));
    e.reason = reason;
    emit(e);
    return out;
  };

  for (;;) {
    const auto next = store_.first_incomplete_run(id);
    if (!next) break;
    db::RunRecord run = *next;
    const std::size_t index = static_cast<std::size_t>(run.campaign_run_number - 1);
    if (index >= campaign.runs.size()) {
      return finish(db::CampaignStatus::kFailed,
                    fmt::format("run {} is not in the stored sequence", run.campaign_run_number));
    }
    RunStatus status = run.status;
    switch (status) {
      case RunStatus::kPending:
        status = execute(run, campaign);
        break;
      case RunStatus::kRunning:
        // A crash left it half-done: never counted, redone per policy.
        store_.mark_run_failed(run.id, "the engine stopped while the run was recording");
        status = RunStatus::kFailed;
        break;
      case RunStatus::kRecorded:
      case RunStatus::kAnalysed:
        status = finish_stages(run, false, "");
        break;
      case RunStatus::kInterrupted:
        // Interrupted by the operator in an earlier session: redone, not counted as a failure.
        store_.add_attempt(run.id);
        continue;
      default:
        break;
    }
    if (status == RunStatus::kComplete) {
      ++out.runs_complete;
      if (interrupts_.kind() == InterruptRequest::kStop) {
        if (!store_.first_incomplete_run(id)) break;
        return finish(db::CampaignStatus::kStopped, "stopped by the operator after a run");
      }
      continue;
    }
    const InterruptRequest::Kind asked = interrupts_.kind();
    if (status == RunStatus::kInterrupted || asked != InterruptRequest::kNone) {
      if (asked == InterruptRequest::kAbort) {
        return finish(db::CampaignStatus::kAborted, "aborted by the operator");
      }
      if (asked == InterruptRequest::kStop) {
        return finish(db::CampaignStatus::kStopped, "stopped by the operator");
      }
      return finish(db::CampaignStatus::kPaused,
                    asked == InterruptRequest::kEmergencyStop ? "emergency stop" : "interrupted");
    }
    // Failed: the campaign's policy. Bounded: never loops on a run that keeps failing.
    ++out.runs_failed;
    const db::RunRecord failed = *store_.run(run.id);
    const bool can_retry = policy.action == seq::FailureAction::kRetry &&
                           failed.attempt <= static_cast<std::int64_t>(policy.retries);
    const seq::FailureAction then =
        can_retry
            ? seq::FailureAction::kRetry
            : (policy.action == seq::FailureAction::kRetry ? policy.when_exhausted : policy.action);
    if (then == seq::FailureAction::kRetry) {
      store_.add_attempt(failed.id);
      continue;
    }
    if (then == seq::FailureAction::kSkip) {
      store_.mark_run_skipped(failed.id, "failure policy: skip after " + failed.exit_reason);
      ++out.runs_skipped;
      continue;
    }
    // The `stop` policy stops the campaign (resumable, docs/campaign.md), it does not fail it.
    return finish(db::CampaignStatus::kStopped,
                  fmt::format("failure policy: stop after run {} ({}) failed: {}",
                              failed.campaign_run_number, failed.name, failed.exit_reason));
  }
  return finish(db::CampaignStatus::kComplete, "");
}

db::RunStatus CampaignEngine::execute(const db::RunRecord& run, const seq::Campaign& campaign) {
  db::crash_point("engine.run.before_start");
  if (run.attempt > 1) {
    // A retry after a fault: the stage latches stall and encoder faults until cleared, and the
    // policy says to try again, so clear them (the event log says the attempt before failed).
    (void)table_.clear_warnings();
  }
  store_.mark_run_started(run.id, devices_);
  db::crash_point("engine.run.started");
  emit(event_for(EngineEvent::Kind::kRunStart, &run));
  const std::size_t index = static_cast<std::size_t>(run.campaign_run_number - 1);

  // A segment carries a duration only for rests and timed rotations; a revolutions phase lasts
  // as long as its ramps and cruise take at the table's acceleration, which the timeline knows
  // (sequences/timeline.hpp, the same arithmetic as the simulated table).
  const seq::RunTiming timing = seq::build_run_timing(campaign, index);
  auto phase_length = [&](const PhaseRecord& p) {
    return p.index < timing.phases.size() ? timing.phases[p.index].duration_s()
                                          : p.segment.duration_s;
  };
  RecorderHooks hooks;
  hooks.on_phase_start = [&](const PhaseRecord& p) {
    db::crash_point("engine.phase.start");  // between phases (the first: at rest)
    EngineEvent e = event_for(EngineEvent::Kind::kPhase, &run);
    const seq::Phase& phase = campaign.runs[index].phases.at(p.index);
    e.detail = {{"index", p.index + 1},
                {"phases", campaign.runs[index].phases.size()},
                {"describe", seq::describe(phase)},
                {"duration_s", phase_length(p)}};
    emit(e);
  };
  double phase_started_s = 0.0, phase_length_s = 0.0, last_progress_s = -1e9;
  std::size_t readbacks = 0;
  hooks.on_phase_start = [&, on_phase = hooks.on_phase_start](const PhaseRecord& p) {
    phase_started_s = rig::seconds_since_start(p.t_begin);
    phase_length_s = phase_length(p);
    on_phase(p);
  };
  hooks.on_readback = [&](const rig::PositionReading& r) {
    if (r.busy) db::crash_point("engine.motion.readback");  // the table is turning
    ++readbacks;
    // Progress once a second of rig time: the phase's time left, for the console's countdown.
    const double now = rig::seconds_since_start(r.t_host);
    if (now - last_progress_s < 1.0) return;
    last_progress_s = now;
    EngineEvent e = event_for(EngineEvent::Kind::kSamples, &run);
    e.detail = {{"readbacks", readbacks},
                {"angle_deg", r.degrees},
                {"phase_left_s", std::max(0.0, phase_started_s + phase_length_s - now)}};
    emit(e);
  };
  hooks.on_download = [&](const rig::module::DownloadProgress& d) {
    db::crash_point("engine.download.progress");  // mid-download
    EngineEvent e = event_for(EngineEvent::Kind::kDownload, &run);
    e.detail = {{"bytes", d.bytes_received},
                {"total", d.total_bytes},
                {"rate_bytes_per_s", d.rate_bytes_per_s},
                {"eta_s", d.eta_s}};
    emit(e);
  };
  hooks.interrupt_requested = [this] {
    const auto k = interrupts_.kind();
    if (k == InterruptRequest::kEmergencyStop) (void)table_.emergency_stop();
    // `stop` lets the current run finish; the others end it now.
    return k != InterruptRequest::kNone && k != InterruptRequest::kStop;
  };
  hooks.interrupt_reason = [this] {
    switch (interrupts_.kind()) {
      case InterruptRequest::kEmergencyStop:
        return std::string("emergency stop by the operator");
      case InterruptRequest::kAbort:
        return std::string("aborted by the operator");
      default:
        return std::string("interrupted by the operator");
    }
  };

  RecorderOptions options = config_.recorder;
  // Unique on the module's card across databases: a new database with an old card must not meet
  // an "already exists" (the run's uuid is random on hardware, seeded in simulation).
  const std::string name = fmt::format("R{:06d}-{}", run.run_number, run.uuid.substr(0, 8));
  const auto t_record = std::chrono::steady_clock::now();
  const rig::module::ClientStats link_before = module_.stats();
  RunCapture capture = record_run(loop_, table_, module_, campaign, index, name, options, hooks);
  times_.record_s += since(t_record);
  note_link_recovery(run, link_before);
  // Whatever happened: the table is at rest (the recorder stopped it) and the module is not
  // recording; make sure of both on this exit path too.
  (void)table_.stop();
  (void)module_.stop_recording();

  const bool interrupted = capture.fault && capture.fault->kind == RunFault::Kind::kInterrupted;
  const std::string reason = capture.fault ? fault_reason(*capture.fault) : "";
  if (capture.fault) {
    EngineEvent e =
        event_for(interrupted ? EngineEvent::Kind::kInterruption : EngineEvent::Kind::kFault, &run);
    e.reason = reason;
    e.detail = {{"stage", to_string(capture.fault->stage)},
                {"kind", to_string(capture.fault->kind)}};
    emit(e);  // the store's event table is one of the subscribers (StoreEventLog)
  }
  if (!capture.downloaded) {
    if (interrupted) {
      store_.mark_run_interrupted(run.id, reason);
    } else {
      store_.mark_run_failed(run.id, reason.empty() ? "no recording downloaded" : reason);
    }
    EngineEvent e = event_for(EngineEvent::Kind::kRunEnd, &run);
    e.status = interrupted ? "interrupted" : "failed";
    e.reason = reason;
    emit(e);
    return interrupted ? RunStatus::kInterrupted : RunStatus::kFailed;
  }
  db::crash_point("engine.run.downloaded");
  const auto t_store = std::chrono::steady_clock::now();
  const std::vector<std::uint8_t> log = encode_rig_log(capture);
  store_.store_recording(run.id, db::NewRecording{.bytes = capture.recording,
                                                  .source = db::RecordingSource::kDownload,
                                                  .file_name = capture.recording_name,
                                                  .expected_crc32c = capture.info.crc32c,
                                                  .rig_log = log,
                                                  .rig_log_format = std::string(kRigLogFormat)});
  times_.store_recording_s += since(t_store);
  db::crash_point("engine.run.recording_stored");
  {
    EngineEvent e = event_for(EngineEvent::Kind::kStage, &run);
    e.detail = {{"stage", "recording"}, {"bytes", capture.recording.size()}};
    emit(e);
  }
  if (interrupted) {
    // Kept (nothing recorded is lost), but the run is redone on resume.
    store_.mark_run_interrupted(run.id, reason);
    EngineEvent e = event_for(EngineEvent::Kind::kRunEnd, &run);
    e.status = "interrupted";
    e.reason = reason;
    emit(e);
    return RunStatus::kInterrupted;
  }
  return finish_stages(*store_.run(run.id), capture.fault.has_value(), reason);
}

db::RunStatus CampaignEngine::finish_stages(const db::RunRecord& run, bool had_fault,
                                            const std::string& reason) {
  std::string failure = reason;
  try {
    if (!store_.load_truth(run.id) && run.kind != db::RunKind::kStatic) {
      const auto t_truth = std::chrono::steady_clock::now();
      const auto truth = analysis::reconstruct_stored_truth(store_, run.id, config_.truth);
      times_.truth_s += since(t_truth);
      db::crash_point("engine.run.truth_stored");
      EngineEvent e = event_for(EngineEvent::Kind::kStage, &run);
      e.detail = {{"stage", "truth"},
                  {"flags", truth.truth.flags},
                  {"max_deviation_deg", truth.truth.max_deviation_deg}};
      emit(e);
      if (!truth.truth.flags.empty() && failure.empty()) {
        bool deviation = std::find(truth.truth.flags.begin(), truth.truth.flags.end(),
                                   "readback_deviation") != truth.truth.flags.end();
        if (deviation) {
          failure = fmt::format("truth: the table departed from its profile by {:.3f}°",
                                truth.truth.max_deviation_deg);
        }
      }
    }
    const auto t_analysis = std::chrono::steady_clock::now();
    // Analyses: all of them, unless a crash left some stored (resume): then only those missing.
    analysis::StoredRunOptions options = config_.analysis;
    if (run.status == RunStatus::kAnalysed && run.kind != db::RunKind::kStatic) {
      const auto stored = store_.load_analyses(run.id);
      std::vector<std::string> names = options.pipeline.estimators;
      if (names.empty()) {
        for (std::string_view n : est::estimator_names()) names.emplace_back(n);
      }
      // Stored ones are complete (one transaction each); redo the set only if any is missing.
      const std::size_t inits =
          options.pipeline.init_modes.empty() ? 2 : options.pipeline.init_modes.size();
      if (stored.size() < names.size() * inits) {
        std::vector<std::string> missing;
        for (const auto& name : names) {
          const auto have = std::count_if(stored.begin(), stored.end(),
                                          [&](const auto& a) { return a.estimator == name; });
          if (static_cast<std::size_t>(have) < inits) missing.push_back(name);
        }
        options.pipeline.estimators = missing;
        analysis::analyse_stored_run(store_, run.id, options);
      }
    } else if (run.status != RunStatus::kAnalysed) {
      analysis::analyse_stored_run(store_, run.id, options);
    }
    times_.analysis_s += since(t_analysis);
    db::crash_point("engine.run.analysed");
    EngineEvent e = event_for(EngineEvent::Kind::kStage, &run);
    e.detail = {{"stage", "analysis"}};
    emit(e);
  } catch (const std::exception& ex) {
    failure = std::string("analysis: ") + ex.what();
    had_fault = true;
  }
  EngineEvent e = event_for(EngineEvent::Kind::kRunEnd, &run);
  if (had_fault || !failure.empty()) {
    store_.mark_run_failed(run.id, failure.empty() ? "failed" : failure);
    e.status = "failed";
    e.reason = failure;
    emit(e);
    return RunStatus::kFailed;
  }
  store_.mark_run_complete(run.id);
  db::crash_point("engine.run.complete");
  e.status = "complete";
  emit(e);
  return RunStatus::kComplete;
}

}  // namespace imurig::campaign
