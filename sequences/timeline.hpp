// The timeline of a campaign, computed with no hardware: per run and phase the start and end
// times (ramps at the campaign's table acceleration), the expected samples and bytes, and the
// total time (the ETA of `rig plan`).
//
// Runs follow each other back to back: the time the engine spends between records (checking
// devices, configuring the sensor, syncing clocks, downloading, analysing) is not included, so
// the ETA is the recording time, a lower bound of the campaign's wall time.
#pragma once

#include <cstddef>
#include <string>
#include <vector>

#include "sequences/sequence.hpp"
#include "sequences/storage_estimate.hpp"

namespace imurig::seq {

struct PhaseTiming {
  std::size_t index = 0;  // into Run::phases
  Phase::Kind kind = Phase::Kind::kRest;
  double start_s = 0.0;  // from the start of the run's record
  double end_s = 0.0;
  double ramp_s = 0.0;         // each ramp (up and down) of a rotation; 0 at rest
  double cruise_s = 0.0;       // at the peak rate
  double peak_rate_dps = 0.0;  // signed; below |rate_dps| when the phase is too short for it
  double angle_deg = 0.0;      // signed angle turned

  double duration_s() const { return end_s - start_s; }
};

struct RunTiming {
  std::size_t index = 0;  // into Campaign::runs
  std::string name;
  double start_s = 0.0;       // campaign clock: when this run's record starts
  double record_s = 0.0;      // record length: record_length_s, or where the phases end
  double phases_end_s = 0.0;  // end of the last phase (after record_s if the run does not fit)
  bool has_motion = false;
  double motion_start_s = 0.0;      // first rotation's start, from the record's start (has_motion)
  double motion_end_s = 0.0;        // last rotation's end
  std::vector<PhaseTiming> phases;  // one per Run::phases entry, rest_until_end resolved
  SampleCounts samples;             // expected over record_s
  double bytes = 0.0;               // estimated recording size (storage_estimate.hpp)

  /// Campaign clock at which the run is over: its record, or its phases if they are longer.
  double end_s() const { return start_s + (phases_end_s > record_s ? phases_end_s : record_s); }
};

struct Timeline {
  std::vector<RunTiming> runs;
  double total_s = 0.0;  // ETA: end of the last run on the campaign clock
  SampleCounts samples;
  double bytes = 0.0;
};

/// Throws std::invalid_argument naming the run and phase when a value makes time undefined
/// (non-finite, a negative duration, a zero rate, non-positive revolutions or acceleration): the
/// validator reports all of those as errors, so a campaign without validation errors always has
/// a timeline.
Timeline build_timeline(const Campaign& campaign, const RecordSizes& sizes = {});

/// Timing of one run on its own (start_s = 0).
RunTiming build_run_timing(const Campaign& campaign, std::size_t run_index,
                           const RecordSizes& sizes = {});

/// "1 h 02 min 05 s", "12 min 00 s", "40.0 s".
std::string format_duration(double seconds);

}  // namespace imurig::seq
