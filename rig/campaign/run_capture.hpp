// Everything one run on the rig produced (docs/campaign.md, "Truth on the rig"): the exact
// recording bytes, and beside them what the truth is reconstructed from: the stage's position
// read-backs stamped on the host clock, the motion commands as the host expected them to run, and
// the time-sync exchanges that map the host clock onto the module's ticks.
#pragma once

#include <cstddef>
#include <cstdint>
#include <optional>
#include <string>
#include <vector>

#include "firmware-protocol/messages.hpp"
#include "firmware-protocol/sensor_config.hpp"
#include "rig/devices/module/module_client.hpp"
#include "rig/devices/turntable/turntable.hpp"
#include "sequences/motion_segments.hpp"

namespace imurig::campaign {

/// The clock fit of a run keeps the fastest quarter of its time-sync exchanges: with host jitter
/// on both directions, only exchanges fast both ways have midpoints near the true instant.
inline constexpr double kClockFitKeepFraction = 0.25;

/// One executed phase, on the host clock.
struct PhaseRecord {
  std::size_t index = 0;  // into the run's phases (= its motion segments)
  seq::MotionSegment segment;
  rig::RigClock::time_point t_begin{};
  rig::RigClock::time_point t_end{};
  rig::CommandedMotion motion;  // the phase's motion command; kind kNone for a rest
  rig::CommandedMotion stop;    // a rotation given as a duration: its stop command
};

/// Why a run did not record to its end (the engine turns it into a run status and reason).
struct RunFault {
  enum class Stage { kDevices, kConfigure, kClockSync, kStart, kMotion, kRecording, kDownload };
  enum class Kind { kDevice, kStage, kModule, kLink, kInterrupted };
  Stage stage = Stage::kDevices;
  Kind kind = Kind::kDevice;
  std::string message;  // names the device, its port and what it said
};
std::string_view to_string(RunFault::Stage stage);
std::string_view to_string(RunFault::Kind kind);

struct RunCapture {
  rig::StageIdentity stage;
  fw::IdentifyResponse module;
  fw::SensorConfig sensor;  // as the module confirmed it
  double degrees_per_microstep = 0.0;
  double accel_dps2 = 0.0;  // the stage's acceleration in effect (after rounding)

  std::string recording_name;
  fw::StartRecordingResponse start;
  rig::RigClock::time_point t_record_start{};  // host midpoint of the start request and reply

  std::vector<rig::module::TimeSyncExchange> sync;  // before, during and after the record
  rig::module::ClockFit clock;                      // module µs = offset + rate · host µs

  std::vector<rig::PositionReading> readbacks;  // in time order
  std::vector<PhaseRecord> phases;

  fw::RecordingInfo info;               // the module's listing of the recording
  std::vector<std::uint8_t> recording;  // exactly the downloaded bytes, CRC-verified
  bool downloaded = false;

  std::optional<RunFault> fault;  // set when the run did not go as planned
};

}  // namespace imurig::campaign
