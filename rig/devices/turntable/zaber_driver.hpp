// The Zaber ASCII turntable driver over a ByteStream + EventLoop. It speaks through zaber_codec
// (the one place of the grammar), checks every reply (RJ reasons and warning flags become typed
// errors), matches replies to requests by message id, handles alerts that arrive between replies,
// and raises faults while a motion runs. See docs/turntable.md for the protocol, units, retries and
// fault handling.
//
// Retries. A request without a valid reply in reply_timeout is re-sent — with a fresh message id,
// so a late reply to the old one is recognised as stray — only if it is idempotent (get, set,
// warnings, warnings clear, move vel, move abs, stop, estop). After a lost reply to `move rel` or
// `home` the driver queries status and position instead: busy, or at the target, means the
// command ran; idle at the start position (or still WR after `home`) proves it never arrived,
// and only then is it sent again; anything else is kMoveStateUnknown.
#pragma once

#include <cstdint>
#include <memory>
#include <optional>
#include <string>
#include <vector>

#include "rig/devices/turntable/turntable.hpp"
#include "rig/devices/turntable/zaber_codec.hpp"
#include "rig/transport/byte_stream.hpp"

namespace imurig::rig::zaber {

// X-RSW60-class rotary stage (1.8° motor steps, 64 microsteps per step, 120:1 worm gear):
// 1.8° / 64 / 120 = 0.000234375° per microstep, 1,536,000 microsteps per turn (docs/turntable.md,
// "Units"). Take the value of your stage from its data sheet.
inline constexpr double kDefaultDegreesPerMicrostep = 0.000234375;
inline constexpr int kDefaultResolution = 64;
// Wire units: V = microsteps/s × 1.6384; A = microsteps/s² × 1.6384 / 10000.
inline constexpr double kVelocityUnitsPerMicrostepPerS = 1.6384;
inline constexpr double kAccelUnitsPerMicrostepPerS2 = 1.6384 / 10000.0;

struct DriverConfig {
  int device = 1;  // daisy-chain address 1..99
  int axis = 1;
  // From the rig configuration (the stage's data sheet), valid at `resolution` microsteps per
  // step; identify() rescales it if the device reports another resolution.
  double degrees_per_microstep = kDefaultDegreesPerMicrostep;
  int resolution = kDefaultResolution;
  // > 0: the device reports `pos` modulo this many microsteps (a cyclic rotary stage); the
  // driver unwraps it against the commanded profile so read-backs count whole turns.
  std::int64_t position_cycle_microsteps = 0;
  RigClock::duration reply_timeout = std::chrono::milliseconds(200);
  int max_attempts = 3;         // sends of one idempotent request (>= 1)
  bool checksums = true;        // send :CC and, after `set comm.checksum 1`, require it on replies
  bool alerts = true;           // `set comm.alert 1`: faults arrive between polls too
  double max_rate_dps = 0.0;    // rig limit beyond the device's maxspeed (0: none)
  double max_accel_dps2 = 0.0;  // rig limit on set_acceleration (0: none beyond the device's)
  bool require_home = false;    // refuse motion while WR (no reference position)
  int full_status_every = 10;   // poll(): a device-scope `warnings` every N polls (0: never)

  // Throws std::invalid_argument naming the field.
  void validate() const;
};

struct DriverStats {
  std::uint64_t commands = 0;              // command lines sent
  std::uint64_t retries = 0;               // re-sends of idempotent requests
  std::uint64_t timeouts = 0;              // requests without a valid reply in time
  std::uint64_t lost_motion_replies = 0;   // move rel / home replies lost, resolved by a query
  std::uint64_t motion_resends = 0;        // move rel / home sent again (proven not executed)
  std::uint64_t reject_confirmations = 0;  // rejects sent again before being reported
  std::uint64_t discarded_lines = 0;       // lines that did not parse or check
  std::uint64_t stray_replies = 0;         // valid replies that matched no outstanding request
  std::uint64_t alerts = 0;
  std::uint64_t infos = 0;
  std::uint64_t implausible_positions = 0;  // read-backs faster than the stage can move
};

class ZaberDriver final : public Turntable {
 public:
  // `stream` must outlive the driver. Throws std::invalid_argument for a bad config.
  ZaberDriver(EventLoop& loop, ByteStream& stream, DriverConfig config = {});
  ~ZaberDriver() override;
  ZaberDriver(const ZaberDriver&) = delete;
  ZaberDriver& operator=(const ZaberDriver&) = delete;

  Result<StageIdentity> identify() override;
  Result<void> home(const WaitOptions& wait) override;
  Result<StageLimits> limits() override;
  Result<void> set_acceleration(double accel_dps2) override;
  Result<void> move_velocity(double rate_dps) override;
  Result<void> move_relative(double degrees, double rate_dps) override;
  Result<void> move_revolutions(double revolutions, double rate_dps) override;
  Result<void> stop() override;
  Result<void> emergency_stop() override;
  Result<PositionReading> position() override;
  Result<StageStatus> status() override;
  Result<StageWarnings> warnings() override;
  Result<void> clear_warnings() override;
  Result<PositionReading> poll() override;
  Result<PositionReading> wait_until_idle(const WaitOptions& wait) override;
  const CommandedMotion& commanded_motion() const override { return commanded_; }

  // Relative move by an exact number of microsteps at |rate_dps|.
  Result<void> move_microsteps(std::int64_t microsteps, double rate_dps);

  // One checked request/reply exchange (for tools and tests): the text after the address, e.g.
  // "get system.voltage"; axis 0 for device scope. Retried only if `idempotent`; an RJ reply is
  // an error (kRejected, or the fault that caused it).
  struct Exchange {
    Reply reply;
    RigClock::time_point t_request{};
    RigClock::time_point t_reply{};
  };
  Result<Exchange> request(const std::string& text, int axis, bool idempotent);

  const DriverConfig& config() const noexcept { return config_; }
  const DriverStats& stats() const noexcept;
  double degrees_per_microstep() const noexcept { return deg_per_microstep_; }
  std::optional<TurntableError> latched_fault() const { return latched_fault_; }
  std::optional<std::int64_t> target_microsteps() const { return target_microsteps_; }

  struct Core;

 private:
  Result<Exchange> send_once(const std::string& text, int axis);
  Result<Exchange> exchange_raw(const std::string& text, int axis, bool idempotent);
  Result<Exchange> checked(Result<Exchange> exchange, const std::string& text);
  Result<std::int64_t> get_integer(const std::string& setting, int axis);
  Result<std::string> get_text(const std::string& setting, int axis);
  Result<void> ensure_identified();
  Result<bool> enable_optional_setting(const std::string& text);
  Result<void> enable_comm_settings(std::vector<std::string>& fallbacks);
  Result<void> motion_allowed(const std::string& what);
  Result<std::int64_t> velocity_units(double rate_dps, bool allow_zero);
  Result<void> restore_maxspeed();
  Result<Exchange> send_motion(const std::string& text, const PositionReading& before,
                               std::int64_t expected_target, bool is_home);
  Result<PositionReading> raise_fault(const std::string& flag, const StageStatus* status,
                                      const PositionReading* where);
  std::string where() const;
  std::int64_t unwrap(std::int64_t raw, RigClock::time_point t) const;
  bool plausible(const PositionReading& a, const PositionReading& b) const;

  EventLoop& loop_;
  ByteStream& stream_;
  DriverConfig config_;
  std::shared_ptr<Core> core_;
  int next_id_ = 1;

  bool identified_ = false;
  double deg_per_microstep_;
  std::int64_t microsteps_per_rev_ = 0;
  std::int64_t device_maxspeed_ = 0;   // maxspeed at identify(): the speed limit
  std::int64_t maxspeed_setting_ = 0;  // what the device's maxspeed is now
  std::int64_t accel_ = 0;
  bool homed_ = false;
  std::optional<TurntableError> latched_fault_;
  CommandedMotion commanded_;
  std::optional<std::int64_t> target_microsteps_;
  std::optional<PositionReading> last_reading_;
  std::optional<PositionReading> suspect_reading_;
  int polls_ = 0;
  std::string motion_text_;  // the last motion command, for messages
  // Older firmware refused `set comm.checksum 1` / `set comm.alert 1`: not asked again.
  bool checksum_fallback_ = false;
  bool alert_fallback_ = false;
};

}  // namespace imurig::rig::zaber
