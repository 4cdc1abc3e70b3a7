#include "rig/devices/turntable/zaber_driver.hpp"

#include <array>
#include <cmath>
#include <stdexcept>
#include <variant>

#include <fmt/format.h>

#include "rig/common/wire_trace.hpp"
#include "rig/devices/turntable/zaber_errors.hpp"

namespace imurig::rig::zaber {
namespace {

template <typename... F>
struct Overloaded : F... {
  using F::operator()...;
};
template <typename... F>
Overloaded(F...) -> Overloaded<F...>;

bool reject_needs_confirmation(std::string_view reason) {
  const RejectReason r = parse_reject_reason(reason);
  return r == RejectReason::kBadCommand || r == RejectReason::kBadData ||
         r == RejectReason::kBadAxis || r == RejectReason::kBadMessageId ||
         r == RejectReason::kDeviceOnly || r == RejectReason::kAgain;
}

RigClock::time_point midpoint(RigClock::time_point a, RigClock::time_point b) {
  return a + (b - a) / 2;
}

double seconds(RigClock::duration d) {
  return std::chrono::duration<double>(d).count();
}

double rig_time_s() {
  return std::chrono::duration<double>(RigClock::now().time_since_epoch()).count();
}

std::string_view line_kind(const DeviceMessage& line) {
  return std::visit(Overloaded{[](const Reply&) { return std::string_view("reply"); },
                               [](const Alert&) { return std::string_view("alert"); },
                               [](const Info&) { return std::string_view("info"); }},
                    line);
}

// Every line to and from the stage goes to the wire trace (rig/common/wire_trace.hpp).
void trace_zaber_line(ByteStream& stream, trace::Direction direction, std::string_view type,
                      std::string_view line) {
  if (!trace::active()) return;
  std::string_view text = line;
  while (!text.empty() && (text.back() == '\n' || text.back() == '\r')) text.remove_suffix(1);
  const std::string port = stream.describe();
  trace::record({.device = "zaber",
                 .port = port,
                 .direction = direction,
                 .type = type,
                 .text = text,
                 .raw = std::span(reinterpret_cast<const std::uint8_t*>(line.data()), line.size()),
                 .t_rig_s = rig_time_s()});
}

}  // namespace

void DriverConfig::validate() const {
  auto fail = [](const std::string& field, const std::string& why) {
    throw std::invalid_argument("turntable config: " + field + " " + why);
  };
  if (device < 1 || device > kMaxDevice) fail("device", "must be 1..99");
  if (axis < 0 || axis > kMaxAxis) fail("axis", "must be 0..9");
  if (!std::isfinite(degrees_per_microstep) || degrees_per_microstep <= 0.0) {
    fail("degrees_per_microstep", "must be finite and > 0");
  }
  if (resolution < 1) fail("resolution", "must be >= 1");
  if (position_cycle_microsteps < 0) fail("position_cycle_microsteps", "must be >= 0");
  if (reply_timeout <= RigClock::duration::zero()) fail("reply_timeout", "must be > 0");
  if (max_attempts < 1) fail("max_attempts", "must be >= 1");
  if (!std::isfinite(max_rate_dps) || max_rate_dps < 0.0) fail("max_rate_dps", "must be >= 0");
  if (!std::isfinite(max_accel_dps2) || max_accel_dps2 < 0.0) {
    fail("max_accel_dps2", "must be >= 0");
  }
  if (full_status_every < 0) fail("full_status_every", "must be >= 0");
}

// The reading side: a read is always pending; complete lines are parsed as they arrive, the
// reply to the outstanding request is kept, alerts are noted, everything else is counted.
struct ZaberDriver::Core : std::enable_shared_from_this<Core> {
  ByteStream* stream = nullptr;
  int device = 1;
  LineSplitter splitter{"@#!"};
  std::array<std::uint8_t, 512> buffer{};
  bool reading = false;
  std::error_code link_error;
  bool require_checksum = false;
  ReplyMatcher matcher;
  std::optional<ReplyMatcher::Key> current;
  std::optional<Reply> reply;
  RigClock::time_point reply_time{};
  std::string write_buffer;
  bool writing = false;
  std::error_code write_error;
  std::optional<std::string> alert_fault;  // a run-stopping flag seen in an alert
  DriverStats stats;

  void start_read() {
    if (reading) return;
    reading = true;
    std::weak_ptr<Core> weak = weak_from_this();
    stream->async_read_some(buffer, [weak](const std::error_code& ec, std::size_t n) {
      auto self = weak.lock();
      if (!self) return;
      self->reading = false;
      if (ec) {
        self->link_error = ec;
        return;
      }
      self->splitter.feed(std::span<const std::uint8_t>(self->buffer.data(), n),
                          [&](std::string_view line) { self->on_line(line); });
      self->start_read();
    });
  }

  void on_line(std::string_view line) {
    auto parsed = parse_device_line(
        line, require_checksum ? ChecksumPolicy::kRequired : ChecksumPolicy::kOptional);
    trace_zaber_line(*stream, trace::Direction::kRx,
                     parsed.ok() ? line_kind(*parsed.value) : "noise", line);
    if (!parsed.ok()) {
      ++stats.discarded_lines;  // line noise: the request times out and is retried or queried
      return;
    }
    std::visit(Overloaded{
                   [&](Reply& r) {
                     const auto key = matcher.match(r);
                     if (key && current && *key == *current) {
                       reply = std::move(r);
                       reply_time = RigClock::now();
                     } else {
                       ++stats.stray_replies;  // late reply to a timed-out request, or another's
                     }
                   },
                   [&](Alert& a) {
                     ++stats.alerts;
                     if (a.device == device && run_stopping_error(a.warning)) {
                       alert_fault = a.warning;
                     }
                   },
                   [&](Info&) { ++stats.infos; },
               },
               *parsed.value);
  }
};

ZaberDriver::ZaberDriver(EventLoop& loop, ByteStream& stream, DriverConfig config)
    : loop_(loop), stream_(stream), config_(std::move(config)) {
  config_.validate();
  deg_per_microstep_ = config_.degrees_per_microstep;
  core_ = std::make_shared<Core>();
  core_->stream = &stream_;
  core_->device = config_.device;
  core_->start_read();
}

ZaberDriver::~ZaberDriver() {
  stream_.cancel();
}

const DriverStats& ZaberDriver::stats() const noexcept {
  return core_->stats;
}

std::string ZaberDriver::where() const {
  return fmt::format("{} device {} axis {}", stream_.describe(), config_.device, config_.axis);
}

// --- exchanges ------------------------------------------------------------------------------

Result<ZaberDriver::Exchange> ZaberDriver::send_once(const std::string& text, int axis) {
  if (!stream_.is_open()) {
    return make_turntable_error(TurntableErrc::kTransport, where() + ": stream closed");
  }
  if (!core_->reading) {
    core_->link_error.clear();
    core_->start_read();
  }
  if (core_->writing) {
    loop_.run_until([&] { return !core_->writing; }, RigClock::now() + config_.reply_timeout);
    if (core_->writing) {
      return make_turntable_error(TurntableErrc::kTransport,
                                  where() + ": the previous write did not complete");
    }
  }
  // With checksums, pick the next message id whose :CC holds a hex letter: should line noise
  // eat or change the ':', the checksum digits then turn the last token into something that is
  // no number, and the stage rejects the command instead of running it with a wrong value.
  int id = next_id_;
  for (int k = 0; config_.checksums && k <= kMaxMessageId; ++k) {
    const std::string line = format_command(Command{config_.device, axis, id, text}, true);
    const char c1 = line[line.size() - 3];
    const char c2 = line[line.size() - 2];
    if (c1 >= 'A' || c2 >= 'A') break;
    id = (id + 1) % (kMaxMessageId + 1);
  }
  next_id_ = (id + 1) % (kMaxMessageId + 1);
  const Command command{config_.device, axis, id, text};
  const ReplyMatcher::Key key{config_.device, axis, id};
  core_->matcher.clear();
  core_->matcher.expect(key);
  core_->current = key;
  core_->reply.reset();
  core_->write_buffer = format_command(command, config_.checksums);
  core_->writing = true;
  core_->write_error.clear();
  const auto t_request = RigClock::now();
  trace_zaber_line(stream_, trace::Direction::kTx, text.substr(0, text.find(' ')),
                   core_->write_buffer);
  std::weak_ptr<Core> weak = core_;
  stream_.async_write(std::span<const std::uint8_t>(
                          reinterpret_cast<const std::uint8_t*>(core_->write_buffer.data()),
                          core_->write_buffer.size()),
                      [weak](const std::error_code& ec, std::size_t) {
                        if (auto self = weak.lock()) {
                          self->writing = false;
                          self->write_error = ec;
                        }
                      });
  ++core_->stats.commands;
  loop_.run_until(
      [&] {
        return core_->reply.has_value() || static_cast<bool>(core_->write_error) ||
               (static_cast<bool>(core_->link_error) && !core_->reading);
      },
      t_request + config_.reply_timeout);
  core_->current.reset();
  core_->matcher.clear();
  if (core_->reply) {
    Exchange ex{std::move(*core_->reply), t_request, core_->reply_time};
    core_->reply.reset();
    return ex;
  }
  if (core_->write_error || core_->link_error) {
    const std::error_code ec = core_->write_error ? core_->write_error : core_->link_error;
    return make_turntable_error(TurntableErrc::kTransport,
                                where() + ": '" + text + "': " + ec.message());
  }
  ++core_->stats.timeouts;
  return make_turntable_error(TurntableErrc::kTimeout,
                              fmt::format("{}: no valid reply to '{}' within {:.0f} ms", where(),
                                          text, seconds(config_.reply_timeout) * 1e3));
}

Result<ZaberDriver::Exchange> ZaberDriver::exchange_raw(const std::string& text, int axis,
                                                        bool idempotent) {
  const int timeout_attempts = idempotent ? config_.max_attempts : 1;
  int timeouts = 0;
  std::optional<std::string> last_reject;
  for (int sends = 1;; ++sends) {
    auto r = send_once(text, axis);
    if (!r.ok()) {
      if (r.code() != TurntableErrc::kTimeout) return r;
      if (++timeouts >= timeout_attempts) {
        if (timeout_attempts == 1) return r;
        return make_turntable_error(
            TurntableErrc::kTimeout,
            fmt::format("{} ({} attempts)", r.error().message, timeout_attempts));
      }
      ++core_->stats.retries;
      continue;
    }
    // A reject whose reason line noise can cause is confirmed by a second send before it is
    // reported (a reject means the command was not executed, so sending it again is safe).
    if (!r->reply.accepted && reject_needs_confirmation(r->reply.data) &&
        sends < config_.max_attempts &&
        !(last_reject && *last_reject == r->reply.data && r->reply.data != "AGAIN")) {
      last_reject = r->reply.data;
      ++core_->stats.reject_confirmations;
      continue;
    }
    return r;
  }
}

Result<ZaberDriver::Exchange> ZaberDriver::request(const std::string& text, int axis,
                                                   bool idempotent) {
  return checked(exchange_raw(text, axis, idempotent), text);
}

Result<ZaberDriver::Exchange> ZaberDriver::checked(Result<Exchange> exchange,
                                                   const std::string& text) {
  if (!exchange.ok() || exchange->reply.accepted) return exchange;
  const Reply& r = exchange->reply;
  const RejectReason reason = parse_reject_reason(r.data);
  std::string message = fmt::format("{}: '{}' rejected: {} ({})", where(), text, r.data,
                                    reject_reason_meaning(reason));
  TurntableErrc code = TurntableErrc::kRejected;
  if (r.warning != "--") {
    const StageWarning w = describe_flag(r.warning);
    message += fmt::format("; active warning {} ({})", w.code, w.meaning);
    // Refused because of a fault: the fault is the error.
    if (w.severity == WarningSeverity::kFault) {
      if (const auto e = run_stopping_error(r.warning)) code = *e;
      message += "; clear_warnings() first";
    }
  }
  return make_turntable_error(code, message);
}

Result<std::int64_t> ZaberDriver::get_integer(const std::string& setting, int axis) {
  const std::string text = "get " + setting;
  auto ex = request(text, axis, true);
  if (!ex) return ex.error();
  const auto v = parse_integer(ex->reply.data);
  if (!v) {
    return make_turntable_error(
        TurntableErrc::kBadReply,
        fmt::format("{}: '{}' answered '{}', not an integer", where(), text, ex->reply.data));
  }
  return *v;
}

Result<std::string> ZaberDriver::get_text(const std::string& setting, int axis) {
  const std::string text = "get " + setting;
  auto ex = request(text, axis, true);
  if (!ex) return ex.error();
  return ex->reply.data;
}

// --- identity and limits --------------------------------------------------------------------

// An optional setting: true when the device took it, false when its firmware does not know it
// (RJ BADCOMMAND, older firmware), an error for anything else (no reply, another reject).
Result<bool> ZaberDriver::enable_optional_setting(const std::string& text) {
  auto ex = exchange_raw(text, 0, true);
  if (ex.ok() && !ex->reply.accepted &&
      parse_reject_reason(ex->reply.data) == RejectReason::kBadCommand) {
    return false;
  }
  auto r = checked(std::move(ex), text);
  if (!r) return r.error();
  return true;
}

// Reply checksums and alerts are optional (docs/turntable.md, "Older firmware"): a device that
// does not know the setting keeps working without it, and the fallback is reported once.
Result<void> ZaberDriver::enable_comm_settings(std::vector<std::string>& fallbacks) {
  if (config_.checksums && !checksum_fallback_) {
    auto on = enable_optional_setting("set comm.checksum 1");
    if (!on) {
      TurntableError e = on.error();
      e.message += " (configure checksums = false for a device without comm.checksum)";
      return e;
    }
    core_->require_checksum = *on;
    if (!*on) {
      checksum_fallback_ = true;
      fallbacks.push_back(fmt::format(
          "{}: 'set comm.checksum 1' answered BADCOMMAND (older firmware): requests keep their "
          "checksums, replies are accepted without one",
          where()));
    }
  }
  if (config_.alerts && !alert_fallback_) {
    auto on = enable_optional_setting("set comm.alert 1");
    if (!on) return on.error();
    if (!*on) {
      alert_fallback_ = true;
      fallbacks.push_back(fmt::format(
          "{}: 'set comm.alert 1' answered BADCOMMAND (older firmware): faults are found by "
          "polling only",
          where()));
    }
  }
  return {};
}

Result<StageIdentity> ZaberDriver::identify() {
  StageIdentity id;
  if (auto comm = enable_comm_settings(id.fallbacks); !comm) return comm.error();
  id.port = stream_.describe();
  id.device = config_.device;
  id.axis = config_.axis;
  auto device_id = get_text("deviceid", 0);
  if (!device_id) return device_id.error();
  auto serial = get_text("system.serial", 0);
  if (!serial) return serial.error();
  auto firmware = get_text("version", 0);
  if (!firmware) return firmware.error();
  auto resolution = get_integer("resolution", config_.axis);
  if (!resolution) return resolution.error();
  auto maxspeed = get_integer("maxspeed", config_.axis);
  if (!maxspeed) return maxspeed.error();
  auto accel = get_integer("accel", config_.axis);
  if (!accel) return accel.error();
  if (*resolution < 1 || *maxspeed < 1 || *accel < 0) {
    return make_turntable_error(
        TurntableErrc::kBadReply,
        fmt::format("{}: implausible settings resolution {} maxspeed {} accel {}", where(),
                    *resolution, *maxspeed, *accel));
  }
  // The configured degrees per microstep hold at the configured resolution.
  deg_per_microstep_ = config_.degrees_per_microstep * static_cast<double>(config_.resolution) /
                       static_cast<double>(*resolution);
  const double per_rev = 360.0 / deg_per_microstep_;
  microsteps_per_rev_ = std::abs(per_rev - std::round(per_rev)) < 1e-6 ? std::llround(per_rev) : 0;
  // The limit is the maxspeed found at the first identify: a positioned move sets maxspeed to its
  // own rate, and a later identify (the engine checks the devices before every campaign and run)
  // must not take that for the stage's limit.
  if (!identified_) device_maxspeed_ = *maxspeed;
  maxspeed_setting_ = *maxspeed;
  accel_ = *accel;
  identified_ = true;
  auto st = status();
  if (!st) return st.error();
  homed_ = !st->warnings.has("WR");
  id.device_id = *device_id;
  id.serial = *serial;
  id.firmware = *firmware;
  id.degrees_per_microstep = deg_per_microstep_;
  id.microsteps_per_revolution = microsteps_per_rev_;
  id.homed = homed_;
  id.warnings = st->warnings;
  return id;
}

Result<void> ZaberDriver::ensure_identified() {
  if (identified_) return {};
  auto r = identify();
  if (!r) return r.error();
  return {};
}

Result<StageLimits> ZaberDriver::limits() {
  if (auto r = ensure_identified(); !r) return r.error();
  StageLimits l;
  l.max_rate_dps =
      static_cast<double>(device_maxspeed_) / kVelocityUnitsPerMicrostepPerS * deg_per_microstep_;
  if (config_.max_rate_dps > 0.0) l.max_rate_dps = std::min(l.max_rate_dps, config_.max_rate_dps);
  l.accel_dps2 = static_cast<double>(accel_) / kAccelUnitsPerMicrostepPerS2 * deg_per_microstep_;
  l.max_accel_dps2 = config_.max_accel_dps2;
  return l;
}

// --- motion ---------------------------------------------------------------------------------

Result<void> ZaberDriver::motion_allowed(const std::string& what) {
  if (latched_fault_) {
    return make_turntable_error(
        static_cast<TurntableErrc>(latched_fault_->code.value()),
        fmt::format("'{}' refused: fault latched: {}", what, latched_fault_->message));
  }
  if (config_.require_home && !homed_) {
    return make_turntable_error(
        TurntableErrc::kNotHomed,
        fmt::format("{}: '{}' refused: no reference position (WR); home first", where(), what));
  }
  return {};
}

Result<std::int64_t> ZaberDriver::velocity_units(double rate_dps, bool allow_zero) {
  if (!std::isfinite(rate_dps)) {
    return make_turntable_error(TurntableErrc::kInvalidArgument,
                                fmt::format("{}: rate {} °/s is not finite", where(), rate_dps));
  }
  const double device_limit =
      static_cast<double>(device_maxspeed_) / kVelocityUnitsPerMicrostepPerS * deg_per_microstep_;
  const bool rig_binds = config_.max_rate_dps > 0.0 && config_.max_rate_dps < device_limit;
  const double limit = rig_binds ? config_.max_rate_dps : device_limit;
  if (std::abs(rate_dps) > limit * (1.0 + 1e-9)) {
    return make_turntable_error(
        TurntableErrc::kLimitExceeded,
        rig_binds ? fmt::format("{}: rate {:.3f} °/s exceeds the rig's limit {:.3f} °/s "
                                "(configuration max_rate_dps)",
                                where(), std::abs(rate_dps), limit)
                  : fmt::format("{}: rate {:.3f} °/s exceeds the stage's maxspeed {:.3f} °/s "
                                "(maxspeed = {} read at identify)",
                                where(), std::abs(rate_dps), limit, device_maxspeed_));
  }
  std::int64_t v =
      std::llround(std::abs(rate_dps) / deg_per_microstep_ * kVelocityUnitsPerMicrostepPerS);
  v = std::min(v, device_maxspeed_);
  if (v == 0 && !(allow_zero && rate_dps == 0.0)) {
    return make_turntable_error(
        TurntableErrc::kInvalidArgument,
        fmt::format("{}: rate {} °/s is below the device's velocity unit", where(), rate_dps));
  }
  return rate_dps < 0.0 ? -v : v;
}

Result<void> ZaberDriver::restore_maxspeed() {
  if (maxspeed_setting_ == device_maxspeed_) return {};
  const std::string text = "set maxspeed " + std::to_string(device_maxspeed_);
  auto r = request(text, config_.axis, true);
  if (!r) return r.error();
  maxspeed_setting_ = device_maxspeed_;
  return {};
}

Result<void> ZaberDriver::set_acceleration(double accel_dps2) {
  if (auto r = ensure_identified(); !r) return r.error();
  if (!std::isfinite(accel_dps2) || accel_dps2 <= 0.0) {
    return make_turntable_error(
        TurntableErrc::kInvalidArgument,
        fmt::format("{}: acceleration {} °/s² must be finite and > 0", where(), accel_dps2));
  }
  if (config_.max_accel_dps2 > 0.0 && accel_dps2 > config_.max_accel_dps2 * (1.0 + 1e-9)) {
    return make_turntable_error(
        TurntableErrc::kLimitExceeded,
        fmt::format("{}: acceleration {:.3f} °/s² exceeds the rig's limit {:.3f} °/s² "
                    "(configuration max_accel_dps2)",
                    where(), accel_dps2, config_.max_accel_dps2));
  }
  const std::int64_t a =
      std::llround(accel_dps2 / deg_per_microstep_ * kAccelUnitsPerMicrostepPerS2);
  if (a < 1) {
    return make_turntable_error(
        TurntableErrc::kInvalidArgument,
        fmt::format("{}: acceleration {} °/s² is below the device's unit", where(), accel_dps2));
  }
  const std::string text = "set accel " + std::to_string(a);
  auto ex = exchange_raw(text, config_.axis, true);
  if (ex && !ex->reply.accepted &&
      describe_flag(ex->reply.warning).severity != WarningSeverity::kFault &&
      parse_reject_reason(ex->reply.data) == RejectReason::kBadData) {
    // The device's own range check: out of range is the stage's acceleration limit.
    return make_turntable_error(
        TurntableErrc::kLimitExceeded,
        fmt::format("{}: acceleration {:.3f} °/s² (accel = {}) is outside the stage's range "
                    "(rejected: BADDATA)",
                    where(), accel_dps2, a));
  }
  auto r = checked(std::move(ex), text);
  if (!r) return r.error();
  accel_ = a;
  return {};
}

Result<void> ZaberDriver::move_velocity(double rate_dps) {
  if (auto r = ensure_identified(); !r) return r.error();
  if (auto r = motion_allowed("move vel"); !r) return r.error();
  auto v = velocity_units(rate_dps, true);
  if (!v) return v.error();
  if (auto r = restore_maxspeed(); !r) return r.error();
  auto before = position();
  if (!before) return before.error();
  const std::string text = "move vel " + std::to_string(*v);
  auto ex = request(text, config_.axis, true);
  if (!ex) return ex.error();
  motion_text_ = text;
  commanded_ = CommandedMotion{};
  commanded_.kind = CommandedMotion::Kind::kVelocity;
  commanded_.t_start = midpoint(ex->t_request, ex->t_reply);
  commanded_.start_uncertainty = (ex->t_reply - ex->t_request) / 2;
  commanded_.from_rest = !before->busy;
  commanded_.start_degrees = before->degrees;
  commanded_.rate_dps =
      static_cast<double>(*v) / kVelocityUnitsPerMicrostepPerS * deg_per_microstep_;
  commanded_.accel_dps2 =
      static_cast<double>(accel_) / kAccelUnitsPerMicrostepPerS2 * deg_per_microstep_;
  target_microsteps_.reset();
  return {};
}

Result<void> ZaberDriver::move_relative(double degrees, double rate_dps) {
  if (!std::isfinite(degrees)) {
    return make_turntable_error(TurntableErrc::kInvalidArgument,
                                fmt::format("{}: distance {} ° is not finite", where(), degrees));
  }
  if (auto r = ensure_identified(); !r) return r.error();
  return move_microsteps(std::llround(degrees / deg_per_microstep_), rate_dps);
}

Result<void> ZaberDriver::move_revolutions(double revolutions, double rate_dps) {
  if (!std::isfinite(revolutions) || revolutions <= 0.0) {
    return make_turntable_error(
        TurntableErrc::kInvalidArgument,
        fmt::format("{}: revolutions {} must be finite and > 0 (the direction is the sign of "
                    "the rate)",
                    where(), revolutions));
  }
  if (auto r = ensure_identified(); !r) return r.error();
  // Whole turns are exact integers of microsteps when the stage has an integer count per turn.
  const double per_rev = microsteps_per_rev_ > 0 ? static_cast<double>(microsteps_per_rev_)
                                                 : 360.0 / deg_per_microstep_;
  const std::int64_t steps = std::llround(revolutions * per_rev);
  return move_microsteps(rate_dps < 0.0 ? -steps : steps, rate_dps);
}

Result<void> ZaberDriver::move_microsteps(std::int64_t microsteps, double rate_dps) {
  if (auto r = ensure_identified(); !r) return r.error();
  if (auto r = motion_allowed("move rel"); !r) return r.error();
  auto v = velocity_units(std::abs(rate_dps), false);
  if (!v) return v.error();
  auto before = position();
  if (!before) return before.error();
  if (maxspeed_setting_ != *v) {
    const std::string set = "set maxspeed " + std::to_string(*v);
    auto r = request(set, config_.axis, true);
    if (!r) return r.error();
    maxspeed_setting_ = *v;
  }
  const std::string text = "move rel " + std::to_string(microsteps);
  const std::int64_t target = before->microsteps + microsteps;
  auto ex = send_motion(text, *before, target, false);
  if (!ex) return ex.error();
  motion_text_ = text;
  const double sign = microsteps < 0 ? -1.0 : 1.0;
  commanded_ = CommandedMotion{};
  commanded_.kind = CommandedMotion::Kind::kRelative;
  commanded_.t_start = midpoint(ex->t_request, ex->t_reply);
  commanded_.start_uncertainty = (ex->t_reply - ex->t_request) / 2;
  commanded_.from_rest = !before->busy;
  commanded_.start_degrees = before->degrees;
  commanded_.rate_dps =
      sign * static_cast<double>(*v) / kVelocityUnitsPerMicrostepPerS * deg_per_microstep_;
  commanded_.accel_dps2 =
      static_cast<double>(accel_) / kAccelUnitsPerMicrostepPerS2 * deg_per_microstep_;
  commanded_.distance_degrees = static_cast<double>(microsteps) * deg_per_microstep_;
  target_microsteps_ = target;
  return {};
}

// A non-idempotent motion command (`move rel`, `home`): sent once; a lost reply is resolved by
// querying the stage, never by blindly sending it again.
Result<ZaberDriver::Exchange> ZaberDriver::send_motion(const std::string& text,
                                                       const PositionReading& before,
                                                       std::int64_t expected_target, bool is_home) {
  std::optional<std::string> last_reject;
  for (int send = 1;; ++send) {
    const auto t_request = RigClock::now();
    auto ex = send_once(text, config_.axis);
    if (ex.ok()) {
      // A noise-induced reject: the command did not run, send it again to confirm (as above).
      if (!ex->reply.accepted && reject_needs_confirmation(ex->reply.data) &&
          send < config_.max_attempts && !(last_reject && *last_reject == ex->reply.data)) {
        last_reject = ex->reply.data;
        ++core_->stats.reject_confirmations;
        continue;
      }
      return checked(std::move(ex), text);
    }
    if (ex.code() != TurntableErrc::kTimeout) return ex.error();
    ++core_->stats.lost_motion_replies;
    const auto t_query = RigClock::now();
    auto st = status();
    if (!st) {
      return make_turntable_error(
          TurntableErrc::kMoveStateUnknown,
          fmt::format("{}: reply to '{}' lost and the status query failed: {}", where(), text,
                      st.error().message));
    }
    // The command had arrived by the time the stage answered the query as busy.
    auto ran = [&]() -> Result<Exchange> {
      Exchange synth;
      synth.reply.device = config_.device;
      synth.reply.axis = config_.axis;
      synth.reply.accepted = true;
      synth.reply.busy = st->busy;
      synth.reply.data = "0";
      synth.t_request = t_request;
      synth.t_reply = t_query;
      return synth;
    };
    if (before.busy) {
      return make_turntable_error(
          TurntableErrc::kMoveStateUnknown,
          fmt::format("{}: reply to '{}' lost while the stage was already moving", where(), text));
    }
    if (st->busy) return ran();
    if (is_home) {
      if (!st->warnings.has("WR")) return ran();
    } else {
      auto p = position();
      if (!p) {
        return make_turntable_error(
            TurntableErrc::kMoveStateUnknown,
            fmt::format("{}: reply to '{}' lost and the position query failed: {}", where(), text,
                        p.error().message));
      }
      if (p->microsteps == expected_target) return ran();
      if (p->microsteps != before.microsteps) {
        return make_turntable_error(
            TurntableErrc::kMoveStateUnknown,
            fmt::format("{}: reply to '{}' lost; the stage is idle at {} microsteps, neither "
                        "the start {} nor the target {}",
                        where(), text, p->microsteps, before.microsteps, expected_target));
      }
    }
    // Idle where it started (or still unreferenced after `home`): the command never arrived.
    if (send >= config_.max_attempts) {
      return make_turntable_error(
          TurntableErrc::kTimeout,
          fmt::format("{}: '{}' never reached the stage in {} sends", where(), text, send));
    }
    ++core_->stats.motion_resends;
  }
}

Result<void> ZaberDriver::home(const WaitOptions& wait) {
  if (auto r = ensure_identified(); !r) return r.error();
  if (latched_fault_) {
    return make_turntable_error(static_cast<TurntableErrc>(latched_fault_->code.value()),
                                "'home' refused: fault latched: " + latched_fault_->message);
  }
  if (auto r = restore_maxspeed(); !r) return r.error();
  auto before = position();
  if (!before) return before.error();
  auto ex = send_motion("home", *before, 0, true);
  if (!ex) return ex.error();
  motion_text_ = "home";
  commanded_ = CommandedMotion{};
  commanded_.kind = CommandedMotion::Kind::kHome;
  commanded_.t_start = midpoint(ex->t_request, ex->t_reply);
  commanded_.start_uncertainty = (ex->t_reply - ex->t_request) / 2;
  target_microsteps_ = 0;
  last_reading_.reset();
  auto done = wait_until_idle(wait);
  if (!done) return done.error();
  auto st = status();
  if (!st) return st.error();
  if (st->warnings.has("WR")) {
    return make_turntable_error(TurntableErrc::kNotHomed,
                                where() + ": home ended without a reference position (WR set)");
  }
  homed_ = true;
  last_reading_.reset();
  commanded_.kind = CommandedMotion::Kind::kNone;
  return {};
}

Result<void> ZaberDriver::stop() {
  auto ex = request("stop", config_.axis, true);
  if (!ex) return ex.error();
  commanded_.kind = CommandedMotion::Kind::kStop;
  commanded_.from_rest = false;
  commanded_.t_start = midpoint(ex->t_request, ex->t_reply);
  commanded_.start_uncertainty = (ex->t_reply - ex->t_request) / 2;
  target_microsteps_.reset();
  return {};
}

Result<void> ZaberDriver::emergency_stop() {
  auto ex = request("estop", config_.axis, true);
  if (!ex) return ex.error();
  commanded_.kind = CommandedMotion::Kind::kStop;
  commanded_.from_rest = false;
  commanded_.t_start = midpoint(ex->t_request, ex->t_reply);
  commanded_.start_uncertainty = (ex->t_reply - ex->t_request) / 2;
  target_microsteps_.reset();
  return {};
}

// --- read-backs -----------------------------------------------------------------------------

std::int64_t ZaberDriver::unwrap(std::int64_t raw, RigClock::time_point t) const {
  const std::int64_t n = config_.position_cycle_microsteps;
  if (n <= 0 || commanded_.kind == CommandedMotion::Kind::kHome) return raw;
  double predicted = static_cast<double>(raw);
  if (const auto e = commanded_.expected_degrees(t)) {
    predicted = *e / deg_per_microstep_;
  } else if (last_reading_) {
    predicted = static_cast<double>(last_reading_->microsteps);
  }
  const std::int64_t k =
      std::llround((predicted - static_cast<double>(raw)) / static_cast<double>(n));
  return raw + k * n;
}

bool ZaberDriver::plausible(const PositionReading& a, const PositionReading& b) const {
  if (device_maxspeed_ <= 0) return true;
  // 2 % over the fastest speed the stage was allowed, over the widest timing the two readings
  // admit, plus two microsteps of rounding.
  const double vmax = static_cast<double>(std::max(device_maxspeed_, maxspeed_setting_)) /
                      kVelocityUnitsPerMicrostepPerS * 1.02;
  const double dt =
      std::abs(seconds(b.t_host - a.t_host)) + seconds(a.uncertainty) + seconds(b.uncertainty);
  return std::abs(static_cast<double>(b.microsteps - a.microsteps)) <= vmax * dt + 2.0;
}

Result<PositionReading> ZaberDriver::position() {
  for (int attempt = 0; attempt < config_.max_attempts; ++attempt) {
    auto ex = request("get pos", config_.axis, true);
    if (!ex) return ex.error();
    const auto raw = parse_integer(ex->reply.data);
    if (!raw) {
      return make_turntable_error(
          TurntableErrc::kBadReply,
          fmt::format("{}: 'get pos' answered '{}', not an integer", where(), ex->reply.data));
    }
    PositionReading r;
    r.t_host = midpoint(ex->t_request, ex->t_reply);
    r.uncertainty = (ex->t_reply - ex->t_request) / 2;
    r.microsteps = unwrap(*raw, r.t_host);
    r.degrees = static_cast<double>(r.microsteps) * deg_per_microstep_;
    r.busy = ex->reply.busy;
    r.top_warning = ex->reply.warning;
    const bool unchecked = !last_reading_ || commanded_.kind == CommandedMotion::Kind::kHome;
    if (unchecked || plausible(*last_reading_, r) ||
        (suspect_reading_ && plausible(*suspect_reading_, r))) {
      // Consistent with the last accepted reading, or confirmed by a second one (a real jump).
      last_reading_ = r;
      suspect_reading_.reset();
      return r;
    }
    ++core_->stats.implausible_positions;
    suspect_reading_ = r;
  }
  return make_turntable_error(
      TurntableErrc::kBadReply,
      fmt::format("{}: {} position read-backs disagree with each other and with the stage's "
                  "speed limit",
                  where(), config_.max_attempts));
}

Result<StageStatus> ZaberDriver::status() {
  auto ex = request("warnings", 0, true);
  if (!ex) return ex.error();
  const auto flags = parse_warning_list(ex->reply.data);
  if (!flags) {
    return make_turntable_error(
        TurntableErrc::kBadReply,
        fmt::format("{}: 'warnings' answered '{}'", where(), ex->reply.data));
  }
  StageStatus s;
  s.busy = ex->reply.busy;
  s.warnings = describe_flags(*flags);
  return s;
}

Result<StageWarnings> ZaberDriver::warnings() {
  auto s = status();
  if (!s) return s.error();
  return s->warnings;
}

Result<void> ZaberDriver::clear_warnings() {
  auto ex = request("warnings clear", 0, true);
  if (!ex) return ex.error();
  auto st = status();
  if (!st) return st.error();
  core_->alert_fault.reset();
  for (const StageWarning& w : st->warnings.active) {
    if (const auto code = run_stopping_error(w.code)) {
      latched_fault_ =
          make_turntable_error(*code, fmt::format("{}: {} ({}) still active after 'warnings clear'",
                                                  where(), w.meaning, w.code));
      return *latched_fault_;
    }
  }
  latched_fault_.reset();
  return {};
}

Result<PositionReading> ZaberDriver::raise_fault(const std::string& flag, const StageStatus* status,
                                                 const PositionReading* reading) {
  const StageWarning w = describe_flag(flag);
  const TurntableErrc code = run_stopping_error(flag).value_or(TurntableErrc::kFault);
  std::string message =
      fmt::format("{}: {} ({}) at {:.4f}° during '{}'", where(), w.meaning, flag,
                  reading ? reading->degrees : 0.0, motion_text_.empty() ? "-" : motion_text_);
  const bool busy = (status && status->busy) || (reading && reading->busy);
  if (stops_by_itself(flag)) {
    message += "; the axis stopped itself";
  } else if (busy) {
    auto s = request("stop", config_.axis, true);
    message += s ? "; stopped the stage" : "; stop failed: " + s.error().message;
  }
  message += "; clear_warnings() to continue";
  latched_fault_ = make_turntable_error(code, message);
  core_->alert_fault.reset();
  commanded_.from_rest = false;
  return *latched_fault_;
}

Result<PositionReading> ZaberDriver::poll() {
  if (latched_fault_) return *latched_fault_;
  auto r = position();
  if (!r) return r;
  ++polls_;
  const bool flagged = run_stopping_error(r->top_warning).has_value();
  const bool periodic = config_.full_status_every > 0 && polls_ % config_.full_status_every == 0;
  if (!flagged && !core_->alert_fault && !periodic) return r;
  auto st = status();
  if (!st) return st.error();
  for (const StageWarning& w : st->warnings.active) {
    if (run_stopping_error(w.code)) return raise_fault(w.code, &*st, &*r);
  }
  // An alert's condition may have passed by now; it still interrupted the run.
  if (core_->alert_fault) return raise_fault(*core_->alert_fault, &*st, &*r);
  return r;
}

Result<PositionReading> ZaberDriver::wait_until_idle(const WaitOptions& wait) {
  const auto start = RigClock::now();
  auto next = start;
  for (;;) {
    auto r = poll();
    if (!r) return r;
    if (wait.on_sample) wait.on_sample(*r);
    if (!r->busy) {
      if (auto m = restore_maxspeed(); !m) return m.error();
      // A positioned move must end on its target; anything else is a lost step, a move the
      // stage misread, or an interruption we did not command.
      if (commanded_.kind == CommandedMotion::Kind::kRelative && target_microsteps_ &&
          r->microsteps != *target_microsteps_) {
        return make_turntable_error(
            TurntableErrc::kPositionMismatch,
            fmt::format("{}: '{}' ended at {} microsteps, {} off its target {}", where(),
                        motion_text_, r->microsteps, r->microsteps - *target_microsteps_,
                        *target_microsteps_));
      }
      return r;
    }
    if (RigClock::now() - start >= wait.timeout) {
      return make_turntable_error(TurntableErrc::kTimeout,
                                  fmt::format("{}: still moving {:.1f} s after '{}'", where(),
                                              seconds(RigClock::now() - start), motion_text_));
    }
    next += wait.poll_period;
    if (next < RigClock::now()) next = RigClock::now();
    loop_.run_until([] { return false; }, next);
  }
}

}  // namespace imurig::rig::zaber
