// The campaign model: what a sequence file (sequences/*.toml, format in sequences/README.md)
// describes. Plans are data (Bluesky): the engine interprets a Campaign run by run, `rig plan`
// summarises and limit-checks it with no hardware attached.
//
// Units are the file's, carried in the names (°/s, °/s², s, m): the model is the file's edge.
// The conversion to SI happens once, in to_motion_segments() (sequences/motion_segments.hpp).
#pragma once

#include <functional>
#include <map>
#include <optional>
#include <string>
#include <string_view>
#include <vector>

#include "sequences/mounting.hpp"
#include "sequences/sensor_config.hpp"
#include "sequences/source_pos.hpp"

namespace imurig::seq {

/// The newest sequence file format this program reads (`format = 1`).
inline constexpr int kSequenceFormat = 1;

struct Metadata {
  std::string name;           // required
  std::string operator_name;  // the file's `operator`
  std::string notes;
};

/// What the campaign asks of the rig. The mounting is optional because it is a property of the
/// physical rig: rig.toml states it; a campaign that states one too is checked against it.
struct RigSettings {
  SensorConfig sensor;              // Table 1 by default
  double table_accel_dps2 = 180.0;  // ramps of every rotation (not in the paper: ours)
  std::optional<double> mounting_radius_m;
  std::optional<MountingOrientation> mounting_orientation;
};

/// The campaign's mounting: its own values where given, else `fallback` (rig.toml's, or the
/// paper-default Mounting{}).
Mounting effective_mounting(const RigSettings& rig, const Mounting& fallback = {});

enum class FailureAction { kRetry, kSkip, kStop };
std::string_view to_string(FailureAction action);

/// What the engine does when a run fails (docs/campaign.md, "Failures, interruptions, resume"):
/// retry it a bounded number of times, skip it, or stop the campaign. A campaign never loops on a
/// run that keeps failing.
struct FailurePolicy {
  FailureAction action = FailureAction::kRetry;
  int retries = 2;                                      // kRetry: attempts after the first, 0…100
  FailureAction when_exhausted = FailureAction::kSkip;  // kRetry: then kSkip or kStop
};

/// One phase of a run. Every rotating phase starts and ends at rest (the stage's `move rel` and
/// `move vel` + `stop`), ramping at the campaign's table_accel_dps2.
struct Phase {
  enum class Kind {
    kRest,               // hold still for duration_s
    kRotateFor,          // rotate at rate_dps for duration_s, ramps included
    kRotateRevolutions,  // turn exactly `revolutions` at rate_dps (direction: sign of the rate)
    kRestUntilEnd,       // hold still until the record ends (last phase only)
    kStatic,             // a static record for the Allan analysis: rest for duration_s
  };
  Kind kind = Kind::kRest;
  double duration_s = 0.0;   // kRest, kRotateFor, kStatic (a file's `hours` × 3600)
  double rate_dps = 0.0;     // kRotateFor, kRotateRevolutions: signed cruise rate
  double revolutions = 0.0;  // kRotateRevolutions, > 0
  SourcePos where;           // the phase in the file (its table, or the key that made it)
  SourcePos rate_where;      // the rate's value
  SourcePos amount_where;    // the duration's, revolutions' or hours' value

  bool is_rotation() const { return kind == Kind::kRotateFor || kind == Kind::kRotateRevolutions; }

  static Phase rest(double duration_s);
  static Phase rotate_for(double rate_dps, double duration_s);
  static Phase rotate_revolutions(double rate_dps, double revolutions);
  static Phase rest_until_end();
  static Phase static_hours(double hours);
};

/// "rest", "rotate", "rest_until_end", "static" (the file's `kind`).
std::string_view kind_name(Phase::Kind kind);
/// Human summary: "rest 100 s", "rotate 18 °/s × 13 rev", "rotate 90 °/s for 20 s", "static 7 h".
std::string describe(const Phase& phase);

struct Run {
  std::string name;                       // unique in the campaign
  std::optional<double> record_length_s;  // absent: the record ends when the last phase does
  std::vector<Phase> phases;
  std::string base;               // the run it inherits from ("" if none), informational
  SourcePos where;                // the run's table
  SourcePos record_length_where;  // where record_length_s was written (run or defaults)

  bool has_motion() const;
  /// A static record (Allan analysis): a static phase and no rotation.
  bool is_static() const;
};

struct Campaign {
  int format = kSequenceFormat;
  Metadata metadata;
  RigSettings rig;
  FailurePolicy on_failure;
  std::vector<Run> runs;
  std::string source_file;  // for messages; "" when built in code
  /// Where each campaign-level setting was written, by dotted key: "rig.table_accel_dps2",
  /// "rig.sensor.gyro_range_dps", "on_failure.retries", …; absent when not in the file.
  std::map<std::string, SourcePos, std::less<>> setting_pos;

  SourcePos where(std::string_view setting) const;
};

}  // namespace imurig::seq
