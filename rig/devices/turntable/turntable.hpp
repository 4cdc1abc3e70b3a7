// The turntable as the campaign engine sees it (docs/architecture.md, "Devices"): a small,
// protocol-neutral interface. The Zaber ASCII driver (zaber_driver.hpp) implements it; a second
// protocol (e.g. GRBL for a home-built stepper table) would implement the same interface beside it.
//
// Angles are degrees and rates °/s at this edge (they come from sequence files and the CLI);
// positions carry the stage's integer microsteps too, because the truth of a run is exact in
// microsteps. Every call blocks: it runs the EventLoop (rig/transport/event_loop.hpp) until the
// device has answered or the call's timeout has passed, so simulated devices and other handlers on
// the same loop keep running meanwhile. Calls are made from the top level, never from a handler.
//
// Expected run-time events (timeout, reject, stall, overheat, low voltage) are values: every call
// returns a Result carrying either its value or a TurntableError (docs/conventions.md,
// "Names and errors").
#pragma once

#include <cstdint>
#include <functional>
#include <optional>
#include <stdexcept>
#include <string>
#include <string_view>
#include <system_error>
#include <utility>
#include <vector>

#include "rig/transport/rig_clock.hpp"

namespace imurig::rig {

enum class TurntableErrc {
  kTimeout = 1,       // no valid reply after every allowed attempt
  kTransport,         // the byte stream failed (closed, link down)
  kRejected,          // the device refused the command (the reason is in the message)
  kLimitExceeded,     // a rate or acceleration above the stage's limit, refused before motion
  kInvalidArgument,   // a non-finite or zero rate, a non-positive distance
  kNotHomed,          // no reference position, and the configuration requires one
  kStalled,           // stall detected, the axis stopped itself (Zaber FS)
  kDriverDisabled,    // motor driver disabled by overheating (Zaber FD)
  kEncoderError,      // encoder read error (Zaber FQ)
  kFault,             // another fault flag (Zaber FT, FB, FP, FE, WH, WP, unknown F*)
  kSupplyVoltage,     // supply voltage out of range (Zaber WV)
  kOverTemperature,   // controller temperature high (Zaber WT)
  kUnexpectedLimit,   // a move ended at a limit sensor (Zaber WL)
  kDisplaced,         // displaced while stationary (Zaber WM)
  kMoveStateUnknown,  // a non-idempotent command's reply was lost and the follow-up query could
                      // not tell whether it ran
  kBadReply,          // a reply that checked but made no sense (wrong data type, wrong count)
  kPositionMismatch,  // a positioned move ended off its target
};
const std::error_category& turntable_category() noexcept;
std::error_code make_error_code(TurntableErrc e) noexcept;

struct TurntableError {
  std::error_code code;
  std::string message;  // names the port, the command and what the device said
};

TurntableError make_turntable_error(TurntableErrc code, std::string message);

// The value of a call or its error. Accessing the value of an error is a logic error (throws).
template <typename T>
class [[nodiscard]] Result {
 public:
  Result(T value) : value_(std::move(value)) {}               // NOLINT: implicit by design
  Result(TurntableError error) : error_(std::move(error)) {}  // NOLINT: implicit by design

  bool ok() const noexcept { return value_.has_value(); }
  explicit operator bool() const noexcept { return ok(); }
  const T& value() const {
    if (!value_) throw std::logic_error("turntable Result has no value: " + error_.message);
    return *value_;
  }
  T& value() {
    if (!value_) throw std::logic_error("turntable Result has no value: " + error_.message);
    return *value_;
  }
  const T& operator*() const { return value(); }
  const T* operator->() const { return &value(); }
  const TurntableError& error() const noexcept { return error_; }
  std::error_code code() const noexcept { return error_.code; }

 private:
  std::optional<T> value_;
  TurntableError error_;
};

template <>
class [[nodiscard]] Result<void> {
 public:
  Result() = default;
  Result(TurntableError error) : ok_(false), error_(std::move(error)) {}  // NOLINT

  bool ok() const noexcept { return ok_; }
  explicit operator bool() const noexcept { return ok_; }
  const TurntableError& error() const noexcept { return error_; }
  std::error_code code() const noexcept { return error_.code; }

 private:
  bool ok_ = true;
  TurntableError error_;
};

enum class WarningSeverity { kFault, kWarning, kNotice };

// What a device warning means for a run, independent of the protocol's flag names.
enum class StageCondition {
  kStall,
  kOverheat,
  kEncoderError,
  kOtherFault,
  kSupplyVoltage,
  kTemperature,
  kUnexpectedLimit,
  kDisplaced,
  kNotHomed,
  kInterrupted,
  kOtherNotice,
};

struct StageWarning {
  std::string code;  // the device's own flag, e.g. "FS"
  WarningSeverity severity = WarningSeverity::kNotice;
  StageCondition condition = StageCondition::kOtherNotice;
  std::string meaning;  // "stall detected, the axis stopped itself"
};

struct StageWarnings {
  std::vector<StageWarning> active;  // highest priority first

  bool empty() const noexcept { return active.empty(); }
  bool has(std::string_view code) const noexcept;
  bool has(StageCondition condition) const noexcept;
  bool has_fault() const noexcept;
  // "FS (stall detected, the axis stopped itself), WR (no reference position)", or "none".
  std::string summary() const;
};

struct StageIdentity {
  std::string port;  // ByteStream::describe()
  int device = 0;
  int axis = 0;
  std::string device_id;
  std::string serial;
  std::string firmware;
  double degrees_per_microstep = 0.0;  // in effect (after the resolution check)
  std::int64_t microsteps_per_revolution = 0;
  bool homed = false;
  StageWarnings warnings;
  // Optional settings the device refused, with what is done instead; given by the first
  // identify() that met them only, so a caller prints each once.
  std::vector<std::string> fallbacks;
};

struct StageLimits {
  double max_rate_dps = 0.0;    // the device's maxspeed at identify()
  double accel_dps2 = 0.0;      // the acceleration in effect (0: the device's unlimited)
  double max_accel_dps2 = 0.0;  // the rig configuration's limit (0: none beyond the device's)
};

// A position read-back: the truth of a run (docs/campaign.md, "Truth on the rig"). t_host is the
// midpoint of the request's start and the reply's arrival on RigClock; the device sampled its
// position somewhere in [t_host − uncertainty, t_host + uncertainty].
struct PositionReading {
  std::int64_t microsteps = 0;  // unwrapped stage counter
  double degrees = 0.0;
  RigClock::time_point t_host{};
  RigClock::duration uncertainty{};
  bool busy = false;
  std::string top_warning;  // the reply's warning field: "--" or the highest-priority flag
};

struct StageStatus {
  bool busy = false;
  StageWarnings warnings;
};

// The motion last commanded, as the host expects it to run (a trapezoid from rest under the
// acceleration in effect), anchored at the midpoint of the motion command's request and reply.
// Between read-backs the truth is interpolated with it (docs/campaign.md, "Truth on the rig").
struct CommandedMotion {
  enum class Kind { kNone, kVelocity, kRelative, kHome, kStop };
  Kind kind = Kind::kNone;
  RigClock::time_point t_start{};
  RigClock::duration start_uncertainty{};
  bool from_rest = false;  // the profile below is known only for a start from rest
  double start_degrees = 0.0;
  double rate_dps = 0.0;          // signed cruise rate the device will use (after rounding)
  double accel_dps2 = 0.0;        // acceleration the device will use (after rounding)
  double distance_degrees = 0.0;  // kRelative: signed distance

  // Expected angle at t, for a motion from rest (nullopt otherwise, or for kHome / kStop).
  std::optional<double> expected_degrees(RigClock::time_point t) const;
};

struct WaitOptions {
  RigClock::duration poll_period = std::chrono::milliseconds(20);  // 50 Hz
  RigClock::duration timeout = std::chrono::hours(2);
  std::function<void(const PositionReading&)> on_sample;  // every accepted read-back
};

class Turntable {
 public:
  virtual ~Turntable() = default;

  // Reads identity and limits, switches on the protocol's safety features (checksums, alerts).
  virtual Result<StageIdentity> identify() = 0;
  // Homes (sets the reference position) and waits until the stage is idle again.
  virtual Result<void> home(const WaitOptions& wait) = 0;
  virtual Result<StageLimits> limits() = 0;
  // Refused with kLimitExceeded above the configured limit, before anything is sent.
  virtual Result<void> set_acceleration(double accel_dps2) = 0;
  // Constant signed rate until stop(): a phase given as a duration. Returns once accepted.
  virtual Result<void> move_velocity(double rate_dps) = 0;
  // Relative move by signed `degrees` at |rate_dps|: ends at an exact angle. Returns once
  // accepted; follow with wait_until_idle().
  virtual Result<void> move_relative(double degrees, double rate_dps) = 0;
  // Exactly `revolutions` (> 0) full turns, direction from the sign of rate_dps (as
  // sim::ProfilePhase::revolutions_at): exact in microsteps.
  virtual Result<void> move_revolutions(double revolutions, double rate_dps) = 0;
  // Decelerated stop; the stage stays busy while it decelerates.
  virtual Result<void> stop() = 0;
  virtual Result<void> emergency_stop() = 0;

  virtual Result<PositionReading> position() = 0;
  virtual Result<StageStatus> status() = 0;
  virtual Result<StageWarnings> warnings() = 0;
  // Clears the persisting warnings; the only way out of a latched fault.
  virtual Result<void> clear_warnings() = 0;

  // One read-back during a motion. Fails when a fault or a run-stopping warning is active: the
  // stage is stopped (if it did not stop itself), the fault is latched, and motion commands are
  // refused until clear_warnings() succeeds.
  virtual Result<PositionReading> poll() = 0;
  // poll() every wait.poll_period until the stage is idle; returns the last read-back.
  virtual Result<PositionReading> wait_until_idle(const WaitOptions& wait) = 0;

  virtual const CommandedMotion& commanded_motion() const = 0;
};

}  // namespace imurig::rig

template <>
struct std::is_error_code_enum<imurig::rig::TurntableErrc> : std::true_type {};
