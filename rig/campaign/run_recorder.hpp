// Records one run on a rig (turntable + module; docs/campaign.md, "One run"): configure the sensor,
// set the table's acceleration, sync the clocks, start the recording, execute the phases while
// logging position read-backs, sync again, download and verify. The campaign engine drives it run
// by run; tests drive it against the simulated stage and module on virtual time.
//
// A phase given in revolutions is a relative move (it ends at an exact angle whatever the host's
// latency); a phase given as a duration is `move vel` then `stop`, the stop sent when the ramp
// down is due. Between read-backs the recorder exchanges a time sync now and then, so the clock
// fit spans the whole record.
//
// Faults never lose what was recorded: on a stage fault (stall, overheat), a module error or an
// interruption the table is stopped, the recording is closed and downloaded if the link allows,
// and the capture says what happened (RunCapture::fault).
#pragma once

#include <chrono>
#include <filesystem>
#include <functional>
#include <string>

#include "rig/campaign/run_capture.hpp"
#include "rig/devices/module/download.hpp"
#include "sequences/sequence.hpp"

namespace imurig::campaign {

using namespace std::chrono_literals;

struct RecorderOptions {
  rig::RigClock::duration poll_period = 20ms;  // position read-backs, 50 Hz
  int sync_exchanges = 16;                     // before and after the record
  rig::RigClock::duration sync_period = 5s;    // a burst during the record (marker on the first)
  int sync_burst = 4;
  rig::RigClock::duration lead_in = 500ms;  // rest logged after the start, before phase 1
  rig::RigClock::duration end_margin = 2s;  // wait beyond the record's end for the module
  rig::module::DownloadOptions download;
  /// Where the download keeps its .part file (resumable after a crash); empty: in memory.
  std::filesystem::path download_dir;
};

/// Hooks for the engine (progress display, interruptions). All optional.
struct RecorderHooks {
  std::function<void(const PhaseRecord&)> on_phase_start;
  std::function<void(const rig::PositionReading&)> on_readback;
  std::function<void(const rig::module::DownloadProgress&)> on_download;
  /// Polled between read-backs: true stops the run (decelerate, close the recording, download);
  /// the capture's fault is then kInterrupted with `interrupt_reason()`.
  std::function<bool()> interrupt_requested;
  std::function<std::string()> interrupt_reason;
};

/// One run of `campaign` (by index) on the devices. Never throws for device trouble: the capture
/// carries the fault. Throws std::invalid_argument for a run that cannot be planned.
RunCapture record_run(rig::EventLoop& loop, rig::Turntable& table,
                      rig::module::ModuleClient& module, const seq::Campaign& campaign,
                      std::size_t run_index, const std::string& recording_name,
                      const RecorderOptions& options = {}, const RecorderHooks& hooks = {});

}  // namespace imurig::campaign
