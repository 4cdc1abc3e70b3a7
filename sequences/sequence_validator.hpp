// Checks a parsed campaign against the physics of the rig and the limits of its devices, with no
// hardware attached: every finding at once, each with its severity, place and message.
//
// Checked: durations (negative, zero, implausibly long), rates (zero, above the stage's maximum
// speed, at or near the gyro's range), the table acceleration (against the stage's maximum),
// rotations too short to reach their rate, phases and revolutions that do not fit the record
// (ramps included, at the campaign's acceleration), motion inside the 60 s the paper's
// initialisation averages at rest, the accelerometer's range against gravity plus the
// centripetal and tangential acceleration at the mounting radius, the sensor settings against
// the BNO055's allowed values, the failure policy, and each run's and the campaign's
// recording size against the module's free storage.
#pragma once

#include <cstddef>
#include <optional>
#include <string>
#include <vector>

#include "sequences/mounting.hpp"
#include "sequences/sequence.hpp"
#include "sequences/storage_estimate.hpp"

namespace imurig::seq {

/// The turntable's limits, from the device (`get maxspeed`, `get accel` converted to degrees) or
/// offline from rig.toml. A limit that is not finite or not > 0 is treated as "no limit".
struct StageLimits {
  double max_speed_dps = 0.0;
  double max_accel_dps2 = 0.0;
};

struct ValidationOptions {
  std::optional<StageLimits> stage;      // absent: rates not checked (one warning says so)
  std::optional<ModuleBudget> module;    // absent: storage not checked
  std::optional<Mounting> rig_mounting;  // the rig's (rig.toml); else the campaign's or default
  double bias_window_s = 60.0;           // the paper's init averages the gyro over the first 60 s
};

enum class Severity { kWarning, kError };
std::string_view to_string(Severity severity);

struct Finding {
  Severity severity = Severity::kError;
  std::string place;    // "table4.toml:12:5"; the file alone when the position is unknown
  std::string context;  // "run 'run3' phase 2", "run 'run3'", or "" for the campaign
  std::string message;
  SourcePos where;
  std::optional<std::size_t> run;    // index into Campaign::runs
  std::optional<std::size_t> phase;  // index into Run::phases
};

/// "table4.toml:12:5: error: run 'run3' phase 2: rate_dps = 900 °/s exceeds …"
std::string to_string(const Finding& finding);

struct ValidationReport {
  std::vector<Finding> findings;  // campaign level first, then run by run, phase by phase

  std::size_t errors() const;
  std::size_t warnings() const;
  bool ok() const { return errors() == 0; }
};

ValidationReport validate(const Campaign& campaign, const ValidationOptions& options = {});

// Bounds beyond which a value is an error whatever the hardware: they keep every derived
// number finite (a campaign that validates always has a timeline).
inline constexpr double kMaxDurationS = 1.0e7;  // ≈ 116 days
inline constexpr double kMaxRateDps = 1.0e5;
inline constexpr double kMinRateDps = 1.0e-3;  // slower turns would take longer than kMaxDurationS
inline constexpr double kMinAccelDps2 = 1.0e-2;
inline constexpr double kMaxRevolutions = 1.0e7;
inline constexpr double kMaxAccelDps2 = 1.0e7;
inline constexpr double kMaxRadiusM = 10.0;

}  // namespace imurig::seq
