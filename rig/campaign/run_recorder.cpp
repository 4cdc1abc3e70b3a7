#include "rig/campaign/run_recorder.hpp"

#include <algorithm>
#include <cmath>
#include <fstream>
#include <iterator>
#include <stdexcept>
#include <utility>

#include <fmt/format.h>

#include "rig/campaign/sensor_setup.hpp"

namespace imurig::campaign {

namespace {

using rig::RigClock;
using TimePoint = RigClock::time_point;

RigClock::duration seconds(double s) {
  return std::chrono::duration_cast<RigClock::duration>(std::chrono::duration<double>(s));
}

class Recorder {
 public:
  Recorder(rig::EventLoop& loop, rig::Turntable& table, rig::module::ModuleClient& module,
           const seq::Campaign& campaign, std::size_t run_index, std::string name,
           const RecorderOptions& options, const RecorderHooks& hooks)
      : loop_(loop),
        table_(table),
        module_(module),
        campaign_(campaign),
        plan_(seq::to_motion_plan(campaign, run_index)),
        options_(options),
        hooks_(hooks) {
    capture_.recording_name = std::move(name);
  }

  RunCapture run() {
    if (identify() && configure() && sync_burst() && start()) {
      execute_phases();
      finish_record();
    }
    return std::move(capture_);
  }

 private:
  // ---- stages ----------------------------------------------------------------------------------

  bool identify() {
    auto stage = table_.identify();
    if (!stage)
      return fail(RunFault::Stage::kDevices, RunFault::Kind::kDevice, stage.error().message);
    capture_.stage = stage.value();
    capture_.degrees_per_microstep = stage.value().degrees_per_microstep;
    auto module = module_.identify();
    if (!module)
      return fail(RunFault::Stage::kDevices, RunFault::Kind::kDevice, module.error().message);
    capture_.module = module.value();
    return true;
  }

  bool configure() {
    auto configured = module_.configure(to_module_config(campaign_.rig.sensor));
    if (!configured) {
      return fail(RunFault::Stage::kConfigure, RunFault::Kind::kModule, configured.error().message);
    }
    capture_.sensor = configured.value();
    auto accel = table_.set_acceleration(campaign_.rig.table_accel_dps2);
    if (!accel)
      return fail(RunFault::Stage::kConfigure, RunFault::Kind::kStage, accel.error().message);
    auto limits = table_.limits();
    if (!limits)
      return fail(RunFault::Stage::kConfigure, RunFault::Kind::kStage, limits.error().message);
    capture_.accel_dps2 = limits.value().accel_dps2;
    return true;
  }

  bool sync_burst() {
    for (int i = 0; i < options_.sync_exchanges; ++i) {
      if (!sync_once(false)) return false;
    }
    return true;
  }

  bool sync_once(bool marker) {
    auto e = module_.time_sync(marker);
    last_sync_ = RigClock::now();
    if (!e) return fail(RunFault::Stage::kClockSync, kind_of(e.error()), e.error().message);
    capture_.sync.push_back(e.value());
    return true;
  }

  // During the record: a short burst, so that each period has one exchange fast both ways.
  bool sync_burst_during() {
    for (int i = 0; i < options_.sync_burst; ++i) {
      if (!sync_once(i == 0)) return false;
    }
    return true;
  }

  bool start() {
    if (!read_back(false)) return false;  // the table's angle at rest before the record
    const auto duration_ms = static_cast<std::uint32_t>(std::llround(plan_.record_s * 1000.0));
    const TimePoint sent = RigClock::now();
    auto started = module_.start_recording(capture_.recording_name, duration_ms);
    const TimePoint answered = RigClock::now();
    if (!started)
      return fail(RunFault::Stage::kStart, kind_of(started.error()), started.error().message);
    capture_.start = started.value();
    capture_.t_record_start = sent + (answered - sent) / 2;
    recording_open_ = true;
    return wait_until(RigClock::now() + options_.lead_in);
  }

  void execute_phases() {
    for (std::size_t i = 0; i < plan_.segments.size(); ++i) {
      PhaseRecord phase;
      phase.index = i;
      phase.segment = plan_.segments[i];
      phase.t_begin = RigClock::now();
      if (hooks_.on_phase_start) hooks_.on_phase_start(phase);
      const bool ok = execute(phase);
      phase.t_end = RigClock::now();
      capture_.phases.push_back(phase);
      if (!ok) {
        bring_table_to_rest();
        return;
      }
    }
    // The rest until the module closes the record (its own clock ends it, record_s after start).
    wait_until(capture_.t_record_start + seconds(plan_.record_s));
  }

  bool execute(PhaseRecord& phase) {
    const seq::MotionSegment& s = phase.segment;
    const double rate_dps = s.rate_rad_s * kRadToDeg;
    switch (s.kind) {
      case seq::MotionSegment::Kind::kRest:
        return wait_until(phase.t_begin + seconds(s.duration_s));
      case seq::MotionSegment::Kind::kRevolutions: {
        auto moved = table_.move_revolutions(s.revolutions, rate_dps);
        if (!moved)
          return fail(RunFault::Stage::kMotion, RunFault::Kind::kStage, moved.error().message);
        phase.motion = table_.commanded_motion();
        return wait_until_idle();
      }
      case seq::MotionSegment::Kind::kDuration: {
        auto moved = table_.move_velocity(rate_dps);
        if (!moved)
          return fail(RunFault::Stage::kMotion, RunFault::Kind::kStage, moved.error().message);
        phase.motion = table_.commanded_motion();
        // The phase's duration includes both ramps: the stop goes out when the ramp down is due.
        const double accel = phase.motion.accel_dps2 > 0 ? phase.motion.accel_dps2 : 1e9;
        const double ramp_s = std::abs(phase.motion.rate_dps) / accel;
        if (!wait_until(phase.motion.t_start + seconds(std::max(0.0, s.duration_s - ramp_s)))) {
          return false;
        }
        auto stopped = table_.stop();
        if (!stopped)
          return fail(RunFault::Stage::kMotion, RunFault::Kind::kStage, stopped.error().message);
        phase.stop = table_.commanded_motion();
        return wait_until_idle();
      }
    }
    return false;
  }

  void finish_record() {
    if (recording_open_) close_recording();
    // Clock sync after the record: with the exchanges before and during it, the fitted rate
    // spans the whole run (50 ppm over 600 s is 30 ms: 8° at 270 °/s if ignored).
    for (int i = 0; i < options_.sync_exchanges; ++i) {
      auto e = module_.time_sync(false);
      if (!e) break;
      capture_.sync.push_back(e.value());
    }
    capture_.clock = rig::module::fit_clock(capture_.sync, kClockFitKeepFraction);
    download();
  }

  void close_recording() {
    // Wait for the module to close the record itself (its duration), then make sure.
    const TimePoint give_up = RigClock::now() + options_.end_margin;
    while (RigClock::now() < give_up) {
      auto status = module_.status();
      if (!status) break;
      if (status.value().state != fw::ModuleState::kRecording) {
        recording_open_ = false;
        return;
      }
      loop_.run_for(options_.poll_period);
    }
    auto stopped = module_.stop_recording();
    if (!stopped && !capture_.fault) {
      fail(RunFault::Stage::kRecording, kind_of(stopped.error()), stopped.error().message);
    }
    recording_open_ = false;
  }

  void download() {
    auto list = module_.list_recordings();
    if (!list) {
      fail_download(list.error().message);
      return;
    }
    const auto it = std::find_if(list.value().begin(), list.value().end(), [&](const auto& r) {
      return r.name.view() == capture_.recording_name;
    });
    if (it == list.value().end()) {
      fail_download("the module lists no recording '" + capture_.recording_name + "'");
      return;
    }
    capture_.info = *it;
    if ((it->flags & fw::kRecordingInterrupted) != 0) {
      // Recovered after a power loss or reset of the module: what was synced survives, the rest
      // of the record is missing. Kept (it is data), but the run did not go as planned.
      fail(RunFault::Stage::kRecording, RunFault::Kind::kModule,
           fmt::format("{}: the module reset during the record; recording '{}' was recovered "
                       "with {} of {} IMU samples",
                       module_.port(), capture_.recording_name, it->imu_samples,
                       static_cast<long long>(
                           std::llround(plan_.record_s * 1e6 / capture_.sensor.imu_period_us))));
    }
    rig::module::DownloadOptions dl = options_.download;
    if (hooks_.on_download) dl.progress = hooks_.on_download;
    if (options_.download_dir.empty()) {
      rig::module::DownloadState state;
      state.reset(*it);
      auto got = rig::module::fetch_recording(module_, *it, state, dl);
      if (!got) {
        fail_download(got.error().message);
        return;
      }
      capture_.recording = std::move(state.data);
    } else {
      const auto out = options_.download_dir / (capture_.recording_name + ".imr");
      auto got = rig::module::download_recording(module_, capture_.recording_name, out, dl);
      if (!got) {
        fail_download(got.error().message);
        return;
      }
      std::ifstream in(out, std::ios::binary);
      capture_.recording.assign(std::istreambuf_iterator<char>(in), {});
    }
    capture_.downloaded = true;
  }

  // ---- waiting with read-backs ----------------------------------------------------------------

  // Reads back every poll period until `until` (and syncs the clock now and then). False on a
  // fault or an interruption.
  bool wait_until(TimePoint until) {
    while (RigClock::now() < until) {
      if (interrupted()) return false;
      const TimePoint next = RigClock::now() + options_.poll_period;
      if (!read_back(true)) return false;
      if (RigClock::now() - last_sync_ >= options_.sync_period && !sync_burst_during())
        return false;
      const TimePoint wake = std::min(next, until);
      if (wake > RigClock::now()) loop_.run_for(wake - RigClock::now());
    }
    return true;
  }

  bool wait_until_idle() {
    for (;;) {
      if (interrupted()) return false;
      const TimePoint next = RigClock::now() + options_.poll_period;
      if (!read_back(true)) return false;
      if (!capture_.readbacks.back().busy) return true;
      if (RigClock::now() - last_sync_ >= options_.sync_period && !sync_burst_during())
        return false;
      if (next > RigClock::now()) loop_.run_for(next - RigClock::now());
    }
  }

  bool read_back(bool during_run) {
    auto r = during_run ? table_.poll() : table_.position();
    if (!r) return fail(RunFault::Stage::kMotion, RunFault::Kind::kStage, r.error().message);
    capture_.readbacks.push_back(r.value());
    if (hooks_.on_readback) hooks_.on_readback(r.value());
    return true;
  }

  bool interrupted() {
    if (!hooks_.interrupt_requested || !hooks_.interrupt_requested()) return false;
    const std::string reason = hooks_.interrupt_reason ? hooks_.interrupt_reason() : "interrupted";
    return fail(RunFault::Stage::kMotion, RunFault::Kind::kInterrupted, reason);
  }

  // After a fault: decelerate (a stage that stopped itself accepts stop too) and log the read-backs
  // until it rests, so the truth knows where the table really went.
  void bring_table_to_rest() {
    (void)table_.stop();
    const TimePoint give_up = RigClock::now() + std::chrono::seconds(30);
    while (RigClock::now() < give_up) {
      auto r = table_.position();
      if (!r) break;
      capture_.readbacks.push_back(r.value());
      if (!r.value().busy) break;
      loop_.run_for(options_.poll_period);
    }
  }

  // ---- faults ---------------------------------------------------------------------------------

  static RunFault::Kind kind_of(const rig::module::ClientError& e) {
    return e.kind == rig::module::ClientError::Kind::kLink ||
                   e.kind == rig::module::ClientError::Kind::kTimeout
               ? RunFault::Kind::kLink
               : RunFault::Kind::kModule;
  }

  bool fail(RunFault::Stage stage, RunFault::Kind kind, std::string message) {
    if (!capture_.fault) capture_.fault = RunFault{stage, kind, std::move(message)};
    return false;
  }

  void fail_download(std::string message) {
    fail(RunFault::Stage::kDownload, RunFault::Kind::kLink, std::move(message));
  }

  rig::EventLoop& loop_;
  rig::Turntable& table_;
  rig::module::ModuleClient& module_;
  const seq::Campaign& campaign_;
  seq::MotionPlan plan_;
  RecorderOptions options_;
  const RecorderHooks& hooks_;
  RunCapture capture_;
  TimePoint last_sync_{};
  bool recording_open_ = false;
};

}  // namespace

RunCapture record_run(rig::EventLoop& loop, rig::Turntable& table,
                      rig::module::ModuleClient& module, const seq::Campaign& campaign,
                      std::size_t run_index, const std::string& recording_name,
                      const RecorderOptions& options, const RecorderHooks& hooks) {
  if (run_index >= campaign.runs.size()) {
    throw std::invalid_argument("record_run: the campaign has no run " + std::to_string(run_index));
  }
  return Recorder(loop, table, module, campaign, run_index, recording_name, options, hooks).run();
}

}  // namespace imurig::campaign
