#include "rig/sim/zaber_stage_sim.hpp"

#include <algorithm>
#include <array>
#include <cmath>
#include <deque>
#include <limits>
#include <random>
#include <stdexcept>
#include <string_view>

#include <fmt/format.h>

#include "estimators/types.hpp"
#include "rig/common/random.hpp"
#include "rig/devices/turntable/zaber_codec.hpp"
#include "rig/devices/turntable/zaber_errors.hpp"

namespace imurig::sim {
namespace {

namespace zc = rig::zaber;

// Wire units (docs/turntable.md, "Units").
constexpr double kVelocityPerMicrostepPerS = 1.6384;
constexpr double kAccelPerMicrostepPerS2 = 1.6384 / 10000.0;
constexpr std::int64_t kInt32Max = std::numeric_limits<std::int32_t>::max();
constexpr std::int64_t kInt32Min = std::numeric_limits<std::int32_t>::min();
// Supply range the stage accepts without WV (a 24 V or 48 V stage supply).
constexpr double kSupplyMinV = 12.0;
constexpr double kSupplyMaxV = 52.0;

rig::RigClock::time_point time_of(double t_s) {
  return rig::RigClock::time_point(
      std::chrono::nanoseconds(static_cast<std::int64_t>(std::ceil(t_s * 1e9))));
}

std::vector<std::string_view> words_of(std::string_view text) {
  std::vector<std::string_view> out;
  std::size_t start = 0;
  while (start < text.size()) {
    const std::size_t sp = text.find(' ', start);
    out.push_back(text.substr(start, sp == std::string_view::npos ? sp : sp - start));
    if (sp == std::string_view::npos) break;
    start = sp + 1;
  }
  return out;
}

void check_config(const ZaberStageConfig& c) {
  auto fail = [](const std::string& field, const std::string& why) {
    throw std::invalid_argument("ZaberStageConfig." + field + ": " + why);
  };
  if (c.device_address < 1 || c.device_address > 99) fail("device_address", "outside 1..99");
  if (!(c.degrees_per_microstep > 0.0) || !std::isfinite(c.degrees_per_microstep)) {
    fail("degrees_per_microstep", "must be finite and > 0");
  }
  if (c.microsteps_per_revolution <= 0) fail("microsteps_per_revolution", "must be > 0");
  if (c.maxspeed_limit <= 0) fail("maxspeed_limit", "must be > 0");
  if (c.maxspeed <= 0 || c.maxspeed > c.maxspeed_limit) fail("maxspeed", "outside 1..limit");
  if (c.accel_limit <= 0) fail("accel_limit", "must be > 0");
  if (c.accel < 0 || c.accel > c.accel_limit) fail("accel", "outside 0..limit");
  if (c.resolution <= 0) fail("resolution", "must be > 0");
}

}  // namespace

struct ZaberStageSim::Impl : std::enable_shared_from_this<Impl> {
  rig::EventLoop& loop;
  std::unique_ptr<rig::ByteStream> stream;
  ZaberStageConfig config;
  zaber::StageTrajectory traj;
  zc::LineSplitter splitter{"/"};
  std::array<std::uint8_t, 256> read_buffer{};
  std::deque<std::string> out;
  std::string writing_line;
  bool writing = false;
  bool reading = false;

  // Settings and state.
  std::int64_t maxspeed = 0;
  std::int64_t accel = 0;
  bool checksum_replies = false;
  bool alerts = false;
  std::int64_t origin = 0;  // world microstep at which the counter reads 0
  bool homed = false;
  bool homing = false;
  double home_target = 0.0;
  std::vector<std::string> latched;  // FS, FQ, NI: until `warnings clear`
  bool overheated = false;
  double voltage = 24.0;

  // Fault injection.
  ZaberFaultConfig faults;
  std::mt19937_64 rng;
  int drop_next = 0;
  int break_next = 0;
  int delay_next = 0;
  rig::RigClock::duration delay{};
  bool stall_angle_armed = false;
  std::vector<std::string> drop_reply_prefixes;
  std::vector<std::string> lose_command_prefixes;
  bool drop_current = false;

  rig::Timer motion_timer;
  rig::Timer stall_timer;
  rig::Timer stall_angle_timer;
  rig::Timer overheat_on;
  rig::Timer overheat_off;
  rig::Timer voltage_on;
  rig::Timer voltage_off;
  rig::Timer read_retry;

  Stats stats;
  std::vector<std::string> executed;

  Impl(rig::EventLoop& l, std::unique_ptr<rig::ByteStream> s, ZaberStageConfig c)
      : loop(l),
        stream(std::move(s)),
        config(std::move(c)),
        traj(static_cast<double>(config.power_up_microsteps)),
        rng(config.faults.seed),
        motion_timer(l),
        stall_timer(l),
        stall_angle_timer(l),
        overheat_on(l),
        overheat_off(l),
        voltage_on(l),
        voltage_off(l),
        read_retry(l) {
    power_up();
  }

  ~Impl() {
    motion_timer.cancel();
    stall_timer.cancel();
    stall_angle_timer.cancel();
    overheat_on.cancel();
    overheat_off.cancel();
    voltage_on.cancel();
    voltage_off.cancel();
    read_retry.cancel();
  }

  static double now_s() { return rig::seconds_since_start(rig::RigClock::now()); }

  void power_up() {
    maxspeed = config.maxspeed;
    accel = config.accel;
    checksum_replies = config.checksum_replies;
    alerts = config.alerts;
    origin = std::llround(traj.at(now_s()).p);
    homed = false;
    homing = false;
    latched.clear();
    overheated = false;
    voltage = config.supply_voltage_v;
  }

  // --- derived values ---------------------------------------------------------------------

  double accel_microsteps() const {
    const std::int64_t a = accel == 0 ? config.accel_limit : accel;
    return static_cast<double>(a) / kAccelPerMicrostepPerS2;
  }
  double speed_microsteps(std::int64_t v) const {
    return static_cast<double>(v) / kVelocityPerMicrostepPerS;
  }

  std::int64_t counter_at(double t) const {
    const std::int64_t c = std::llround(traj.at(t).p) - origin;
    if (!config.wrap_position) return c;
    const std::int64_t n = config.microsteps_per_revolution;
    return ((c % n) + n) % n;
  }

  bool supply_out_of_range() const { return voltage < kSupplyMinV || voltage > kSupplyMaxV; }

  std::vector<std::string> active() const {
    std::vector<std::string> flags = latched;
    if (overheated) {
      flags.emplace_back("FD");
      flags.emplace_back("WT");
    }
    if (supply_out_of_range()) flags.emplace_back("WV");
    if (!homed) flags.emplace_back("WR");
    std::stable_sort(flags.begin(), flags.end(), [](const std::string& a, const std::string& b) {
      return zc::flag_priority(a) < zc::flag_priority(b);
    });
    return flags;
  }

  std::string top_warning() const {
    const auto flags = active();
    return flags.empty() ? "--" : flags.front();
  }

  bool motion_blocked() const {
    const auto flags = active();
    return std::any_of(flags.begin(), flags.end(),
                       [](const std::string& f) { return f == "FS" || f == "FQ" || f == "FD"; });
  }

  void latch(const std::string& flag) {
    if (std::find(latched.begin(), latched.end(), flag) == latched.end()) latched.push_back(flag);
  }

  // --- output -----------------------------------------------------------------------------

  void send_line(std::string line) {
    if (break_next > 0 ||
        (faults.bad_checksum_rate > 0 && uniform01(rng) < faults.bad_checksum_rate)) {
      if (break_next > 0) --break_next;
      // Replace :CC by a wrong one (only a checksummed line has one to break).
      const std::size_t colon = line.rfind(':');
      if (colon != std::string::npos && colon + 2 < line.size()) {
        line[colon + 1] = line[colon + 1] == '0' ? '1' : '0';
        ++stats.checksums_broken;
      }
    }
    out.push_back(std::move(line));
    pump();
  }

  void pump() {
    if (writing || out.empty() || !stream) return;
    writing = true;
    writing_line = std::move(out.front());
    out.pop_front();
    std::weak_ptr<Impl> weak = weak_from_this();
    stream->async_write(
        std::span<const std::uint8_t>(reinterpret_cast<const std::uint8_t*>(writing_line.data()),
                                      writing_line.size()),
        [weak](const std::error_code& ec, std::size_t) {
          auto self = weak.lock();
          if (!self) return;
          self->writing = false;
          if (ec) {
            self->out.clear();
            return;
          }
          self->pump();
        });
  }

  void send_reply(const zc::Reply& reply) {
    ++stats.replies;
    if (drop_current || drop_next > 0 ||
        (faults.drop_reply_rate > 0 && uniform01(rng) < faults.drop_reply_rate)) {
      if (drop_current) {
        drop_current = false;
      } else if (drop_next > 0) {
        --drop_next;
      }
      ++stats.replies_dropped;
      return;
    }
    std::string line = zc::format_reply(reply, checksum_replies);
    if (delay_next > 0) {
      --delay_next;
      auto timer = std::make_shared<rig::Timer>(loop);
      timer->expires_after(delay);
      std::weak_ptr<Impl> weak = weak_from_this();
      timer->async_wait([weak, timer, line = std::move(line)](const boost::system::error_code& ec) {
        if (ec) return;
        if (auto self = weak.lock()) self->send_line(line);
      });
      return;
    }
    send_line(std::move(line));
  }

  void send_alert() {
    if (!alerts) return;
    zc::Alert a;
    a.device = config.device_address;
    a.axis = 1;
    a.busy = traj.moving_at(now_s());
    a.warning = top_warning();
    ++stats.alerts;
    send_line(zc::format_alert(a, checksum_replies));
  }

  // --- input ------------------------------------------------------------------------------

  void start_read() {
    if (reading || !stream) return;
    reading = true;
    std::weak_ptr<Impl> weak = weak_from_this();
    stream->async_read_some(read_buffer, [weak](const std::error_code& ec, std::size_t n) {
      auto self = weak.lock();
      if (!self) return;
      self->reading = false;
      if (ec) {
        // A lost link may come back (a simulated USB unplug); a closed stream or a cancel not.
        if (ec == rig::TransportErrc::kLinkDown || ec == rig::TransportErrc::kTimeout) {
          self->read_retry.expires_after(std::chrono::milliseconds(10));
          self->read_retry.async_wait([weak](const boost::system::error_code& e) {
            if (e) return;
            if (auto s = weak.lock()) s->start_read();
          });
        }
        return;
      }
      self->splitter.feed(std::span<const std::uint8_t>(self->read_buffer.data(), n),
                          [&](std::string_view line) { self->on_line(line); });
      self->start_read();
    });
  }

  void on_line(std::string_view line) {
    ++stats.lines;
    const auto parsed = zc::parse_command(line, zc::ChecksumPolicy::kOptional);
    // A line that does not parse or check is ignored: its address may be garbled too, so no
    // device can know it was meant to answer (the host times out and retries or queries).
    if (!parsed.ok()) {
      ++stats.ignored;
      return;
    }
    const zc::Command& c = *parsed.value;
    if (c.device != 0 && c.device != config.device_address) return;
    if (take_prefix(lose_command_prefixes, c.text)) {
      ++stats.ignored;
      return;
    }
    drop_current = take_prefix(drop_reply_prefixes, c.text);
    execute(c);
    drop_current = false;
  }

  static bool take_prefix(std::vector<std::string>& prefixes, const std::string& text) {
    const auto it = std::find_if(prefixes.begin(), prefixes.end(), [&](const std::string& p) {
      return text.compare(0, p.size(), p) == 0;
    });
    if (it == prefixes.end()) return false;
    prefixes.erase(it);
    return true;
  }

  // --- commands ---------------------------------------------------------------------------

  zc::Reply reply_to(const zc::Command& c, bool ok, std::string data) const {
    zc::Reply r;
    r.device = config.device_address;
    r.axis = c.axis;
    r.message_id = c.message_id <= zc::kMaxMessageId ? c.message_id : -1;
    r.accepted = ok;
    r.busy = traj.moving_at(now_s());
    r.warning = top_warning();
    r.data = std::move(data);
    return r;
  }

  void reject(const zc::Command& c, zc::RejectReason reason) {
    send_reply(reply_to(c, false, std::string(zc::reject_reason_code(reason))));
  }

  void accept(const zc::Command& c, std::string data = "0") {
    executed.push_back(c.text);
    send_reply(reply_to(c, true, std::move(data)));
  }

  static std::optional<std::int64_t> int_arg(const std::vector<std::string_view>& w,
                                             std::size_t i) {
    if (w.size() != i + 1) return std::nullopt;
    return zc::parse_integer(w[i]);
  }

  void execute(const zc::Command& c) {
    if (c.message_id > zc::kMaxMessageId) return reject(c, zc::RejectReason::kBadMessageId);
    if (c.axis > 1) return reject(c, zc::RejectReason::kBadAxis);
    const auto w = words_of(c.text);
    const double t = now_s();
    if (w.empty()) return accept(c);
    const std::string_view verb = w[0];
    if (verb == "home" || verb == "move") {
      if (motion_blocked()) return reject(c, zc::RejectReason::kStatusBusy);
      if (verb == "home") {
        if (w.size() != 1) return reject(c, zc::RejectReason::kBadData);
        start_home(t);
        return accept(c);
      }
      if (w.size() < 2) return reject(c, zc::RejectReason::kBadCommand);
      const auto value = int_arg(w, 2);
      if (w[1] != "vel" && w[1] != "rel" && w[1] != "abs") {
        return reject(c, zc::RejectReason::kBadCommand);
      }
      if (!value || *value < kInt32Min || *value > kInt32Max) {
        return reject(c, zc::RejectReason::kBadData);
      }
      if (w[1] == "vel") {
        if (std::abs(*value) > maxspeed) return reject(c, zc::RejectReason::kBadData);
        interrupt(t);
        traj.run_at(t, speed_microsteps(*value), accel_microsteps());
      } else {
        double target;
        const double here = std::round(traj.at(t).p);
        if (w[1] == "rel") {
          target = here + static_cast<double>(*value);
        } else if (config.wrap_position) {
          const std::int64_t n = config.microsteps_per_revolution;
          if (*value < 0 || *value >= n) return reject(c, zc::RejectReason::kBadData);
          // The nearest world position that reads `value`.
          const double rel = static_cast<double>(*value) - static_cast<double>(counter_at(t));
          const double nd = static_cast<double>(n);
          target = here + rel - nd * std::round(rel / nd);
        } else {
          target = static_cast<double>(origin + *value);
        }
        interrupt(t);
        traj.move_to(t, target, speed_microsteps(maxspeed), accel_microsteps());
      }
      after_plan_change(t);
      return accept(c);
    }
    if (verb == "stop" || verb == "estop") {
      if (w.size() != 1) return reject(c, zc::RejectReason::kBadData);
      interrupt(t);
      if (verb == "stop") {
        traj.stop(t, accel_microsteps());
      } else {
        traj.halt(t);
      }
      after_plan_change(t);
      return accept(c);
    }
    if (verb == "warnings") {
      const auto flags = active();
      std::string data = fmt::format("{:02d}", flags.size());
      for (const std::string& f : flags) data += ' ' + f;
      if (w.size() == 2 && w[1] == "clear") {
        latched.clear();
      } else if (w.size() != 1) {
        return reject(c, zc::RejectReason::kBadData);
      }
      return accept(c, data);
    }
    if (verb == "get") {
      if (w.size() != 2) return reject(c, zc::RejectReason::kBadData);
      return get(c, w[1], t);
    }
    if (verb == "set") {
      if (w.size() != 3) return reject(c, zc::RejectReason::kBadData);
      return set(c, w[1], w[2], t);
    }
    if (verb == "system" && w.size() == 2 && w[1] == "reset") {
      if (c.axis != 0) return reject(c, zc::RejectReason::kDeviceOnly);
      traj.halt(t);
      motion_timer.cancel();
      accept(c);
      power_up();
      return;
    }
    reject(c, zc::RejectReason::kBadCommand);
  }

  static bool device_setting(std::string_view name) {
    return name == "deviceid" || name == "system.serial" || name == "version" ||
           name == "system.voltage" || name == "system.temperature" || name == "comm.alert" ||
           name == "comm.checksum" || name == "system.axiscount";
  }

  bool unknown_on_this_firmware(std::string_view name) const {
    return (name == "comm.checksum" && config.no_comm_checksum) ||
           (name == "comm.alert" && config.no_comm_alert);
  }

  void get(const zc::Command& c, std::string_view name, double t) {
    if (unknown_on_this_firmware(name)) return reject(c, zc::RejectReason::kBadCommand);
    if (device_setting(name) && c.axis != 0) return reject(c, zc::RejectReason::kDeviceOnly);
    if (name == "pos") return accept(c, std::to_string(counter_at(t)));
    if (name == "maxspeed") return accept(c, std::to_string(maxspeed));
    if (name == "accel") return accept(c, std::to_string(accel));
    if (name == "resolution") return accept(c, std::to_string(config.resolution));
    if (name == "limit.cycle.dist") {
      if (!config.wrap_position) return reject(c, zc::RejectReason::kBadCommand);
      return accept(c, std::to_string(config.microsteps_per_revolution));
    }
    const double temperature = overheated ? config.hot_temperature_c : config.temperature_c;
    if (name == "driver.temperature") return accept(c, fmt::format("{:.1f}", temperature));
    if (name == "deviceid") return accept(c, config.device_id);
    if (name == "system.serial") return accept(c, config.serial);
    if (name == "version") return accept(c, config.firmware);
    if (name == "system.voltage") return accept(c, fmt::format("{:.1f}", voltage));
    if (name == "system.temperature") return accept(c, fmt::format("{:.1f}", temperature));
    if (name == "system.axiscount") return accept(c, "1");
    if (name == "comm.alert") return accept(c, alerts ? "1" : "0");
    if (name == "comm.checksum") return accept(c, checksum_replies ? "1" : "0");
    reject(c, zc::RejectReason::kBadCommand);
  }

  void set(const zc::Command& c, std::string_view name, std::string_view text, double t) {
    if (unknown_on_this_firmware(name)) return reject(c, zc::RejectReason::kBadCommand);
    if (device_setting(name) && c.axis != 0) return reject(c, zc::RejectReason::kDeviceOnly);
    const auto value = zc::parse_integer(text);
    if (!value) return reject(c, zc::RejectReason::kBadData);
    const std::int64_t v = *value;
    if (name == "maxspeed") {
      if (v < 1 || v > config.maxspeed_limit) return reject(c, zc::RejectReason::kBadData);
      maxspeed = v;
      return accept(c);
    }
    if (name == "accel") {
      if (v < 0 || v > config.accel_limit) return reject(c, zc::RejectReason::kBadData);
      accel = v;
      return accept(c);
    }
    if (name == "pos") {
      if (v < kInt32Min || v > kInt32Max) return reject(c, zc::RejectReason::kBadData);
      if (config.wrap_position && (v < 0 || v >= config.microsteps_per_revolution)) {
        return reject(c, zc::RejectReason::kBadData);
      }
      origin = std::llround(traj.at(t).p) - v;
      after_plan_change(t);
      return accept(c);
    }
    if (name == "comm.alert" || name == "comm.checksum") {
      if (v != 0 && v != 1) return reject(c, zc::RejectReason::kBadData);
      (name == "comm.alert" ? alerts : checksum_replies) = v == 1;
      return accept(c);
    }
    if (name == "resolution" || name == "deviceid" || name == "system.serial" ||
        name == "version" || name == "system.voltage" || name == "system.temperature" ||
        name == "driver.temperature" || name == "system.axiscount" || name == "limit.cycle.dist") {
      return reject(c, zc::RejectReason::kBadData);  // read-only in the simulator
    }
    reject(c, zc::RejectReason::kBadCommand);
  }

  // --- motion -----------------------------------------------------------------------------

  void interrupt(double t) {
    if (traj.moving_at(t)) latch("NI");
    homing = false;
  }

  void start_home(double t) {
    interrupt(t);
    // The home sensor in the negative direction (or here): the largest sensor position <= p.
    const double p = traj.at(t).p;
    const double n = static_cast<double>(config.microsteps_per_revolution);
    const double sensor = static_cast<double>(config.home_sensor_microsteps);
    home_target = sensor + n * std::floor((p - sensor) / n);
    homing = true;
    traj.move_to(t, home_target, speed_microsteps(maxspeed), accel_microsteps());
    after_plan_change(t);
    if (!traj.moving_at(t)) finish_motion(t);
  }

  void after_plan_change(double t) {
    motion_timer.cancel();
    const auto end = traj.planned_end();
    if (end && std::isfinite(*end) && *end > t) {
      motion_timer.expires_at(time_of(*end));
      std::weak_ptr<Impl> weak = weak_from_this();
      motion_timer.async_wait([weak](const boost::system::error_code& ec) {
        if (ec) return;
        if (auto self = weak.lock()) self->on_motion_timer();
      });
    }
    arm_stall_angle(t);
  }

  void on_motion_timer() {
    const double t = now_s();
    if (traj.moving_at(t)) return after_plan_change(t);
    finish_motion(t);
    send_alert();
  }

  void finish_motion(double t) {
    if (homing && std::abs(traj.at(t).p - home_target) < 0.5) {
      origin = std::llround(home_target);
      homed = true;
    }
    homing = false;
  }

  void arm_stall_angle(double t) {
    stall_angle_timer.cancel();
    if (!stall_angle_armed || !faults.stall_at_deg) return;
    const double world =
        static_cast<double>(origin) + *faults.stall_at_deg / config.degrees_per_microstep;
    const auto when = traj.first_crossing(t, world);
    if (!when) return;
    stall_angle_timer.expires_at(time_of(*when));
    std::weak_ptr<Impl> weak = weak_from_this();
    stall_angle_timer.async_wait([weak](const boost::system::error_code& ec) {
      if (ec) return;
      auto self = weak.lock();
      if (!self) return;
      self->stall_angle_armed = false;
      self->stall(now_s());
    });
  }

  void stall(double t) {
    if (!traj.moving_at(t)) return;
    traj.halt(t);
    homing = false;
    latch("FS");
    after_plan_change(t);
    send_alert();
  }

  void set_overheated(bool on) {
    const double t = now_s();
    overheated = on;
    if (on && traj.moving_at(t)) {
      traj.halt(t);  // the driver is disabled: the motor holds no torque, the table stops
      homing = false;
      after_plan_change(t);
    }
    send_alert();
  }

  void set_voltage(double v) {
    const bool was = supply_out_of_range();
    voltage = v;
    if (was != supply_out_of_range()) send_alert();
  }

  template <typename F>
  void at_time(rig::Timer& timer, double t_s, F action) {
    timer.cancel();
    timer.expires_at(time_of(t_s));
    std::weak_ptr<Impl> weak = weak_from_this();
    timer.async_wait([weak, action](const boost::system::error_code& ec) {
      if (ec) return;
      if (auto self = weak.lock()) action(*self);
    });
  }

  void apply_faults(const ZaberFaultConfig& f) {
    faults = f;
    rng.seed(f.seed);
    stall_timer.cancel();
    overheat_on.cancel();
    overheat_off.cancel();
    voltage_on.cancel();
    voltage_off.cancel();
    if (f.stall_at_s) at_time(stall_timer, *f.stall_at_s, [](Impl& s) { s.stall(now_s()); });
    if (f.overheat) {
      at_time(overheat_on, f.overheat->start_s, [](Impl& s) { s.set_overheated(true); });
      at_time(overheat_off, f.overheat->start_s + f.overheat->duration_s,
              [](Impl& s) { s.set_overheated(false); });
    }
    if (f.low_voltage) {
      const double low = f.low_voltage_v;
      at_time(voltage_on, f.low_voltage->start_s, [low](Impl& s) { s.set_voltage(low); });
      at_time(voltage_off, f.low_voltage->start_s + f.low_voltage->duration_s,
              [](Impl& s) { s.set_voltage(s.config.supply_voltage_v); });
    }
    stall_angle_armed = f.stall_at_deg.has_value();
    arm_stall_angle(now_s());
  }
};

ZaberStageSim::ZaberStageSim(rig::EventLoop& loop, std::unique_ptr<rig::ByteStream> stream,
                             ZaberStageConfig config) {
  check_config(config);
  if (!stream) throw std::invalid_argument("ZaberStageSim: no byte stream");
  const ZaberFaultConfig faults = config.faults;
  impl_ = std::make_shared<Impl>(loop, std::move(stream), std::move(config));
  impl_->apply_faults(faults);
  impl_->start_read();
}

ZaberStageSim::~ZaberStageSim() {
  if (impl_ && impl_->stream) impl_->stream->cancel();
}

TableState ZaberStageSim::state(double t_s) const {
  const zaber::Kinematics k = impl_->traj.at(t_s);
  const double scale = impl_->config.degrees_per_microstep * kDegToRad;
  return TableState{k.p * scale, k.v * scale, k.a * scale};
}

double ZaberStageSim::motion_start_s() const {
  return impl_->traj.motion_start();
}
double ZaberStageSim::motion_end_s() const {
  return impl_->traj.motion_end();
}

std::int64_t ZaberStageSim::counter() const {
  return impl_->counter_at(Impl::now_s());
}
double ZaberStageSim::world_microsteps(double t_s) const {
  return impl_->traj.at(t_s).p;
}
bool ZaberStageSim::busy() const {
  return impl_->traj.moving_at(Impl::now_s());
}
bool ZaberStageSim::homed() const {
  return impl_->homed;
}
std::vector<std::string> ZaberStageSim::active_warnings() const {
  return impl_->active();
}
std::int64_t ZaberStageSim::maxspeed() const {
  return impl_->maxspeed;
}
std::int64_t ZaberStageSim::accel() const {
  return impl_->accel;
}
const zaber::StageTrajectory& ZaberStageSim::trajectory() const {
  return impl_->traj;
}
const ZaberStageSim::Stats& ZaberStageSim::stats() const {
  return impl_->stats;
}
const std::vector<std::string>& ZaberStageSim::executed() const {
  return impl_->executed;
}

void ZaberStageSim::stall_now() {
  impl_->stall(Impl::now_s());
}
void ZaberStageSim::set_overheated(bool overheated) {
  impl_->set_overheated(overheated);
}
void ZaberStageSim::set_supply_voltage(double volts) {
  impl_->set_voltage(volts);
}
void ZaberStageSim::drop_next_replies(int n) {
  impl_->drop_next = n;
}
void ZaberStageSim::break_next_checksums(int n) {
  impl_->break_next = n;
}
void ZaberStageSim::delay_next_replies(int n, rig::RigClock::duration delay) {
  impl_->delay_next = n;
  impl_->delay = delay;
}
void ZaberStageSim::drop_reply_to(const std::string& prefix) {
  impl_->drop_reply_prefixes.push_back(prefix);
}
void ZaberStageSim::lose_next_command(const std::string& prefix) {
  impl_->lose_command_prefixes.push_back(prefix);
}
void ZaberStageSim::set_faults(const ZaberFaultConfig& faults) {
  impl_->apply_faults(faults);
}

}  // namespace imurig::sim
