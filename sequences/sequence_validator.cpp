#include "sequences/sequence_validator.hpp"

#include <algorithm>
#include <cmath>
#include <set>
#include <span>
#include <stdexcept>

#include <fmt/format.h>

#include "sequences/motion_math.hpp"
#include "sequences/timeline.hpp"

namespace imurig::seq {
namespace {

bool limited(double limit) {
  return std::isfinite(limit) && limit > 0.0;
}

bool one_of(double value, std::span<const double> allowed) {
  return std::any_of(allowed.begin(), allowed.end(),
                     [&](double a) { return std::abs(value - a) <= 1e-9 * a; });
}

std::string list(std::span<const double> values) {
  std::string out;
  for (std::size_t i = 0; i < values.size(); ++i)
    out += fmt::format("{}{:g}", i ? ", " : "", values[i]);
  return out;
}

std::string megabytes(double bytes) {
  return fmt::format("{:.1f} MB", bytes / 1e6);
}

class Validator {
 public:
  Validator(const Campaign& c, const ValidationOptions& o) : c_(c), o_(o) {}

  ValidationReport run() {
    check_stage();
    check_sensor();
    check_mounting();
    check_policy();
    if (c_.runs.empty()) error(c_.where("name"), {}, {}, "the campaign has no runs");
    std::set<std::string> names;
    for (std::size_t i = 0; i < c_.runs.size(); ++i) {
      const Run& run = c_.runs[i];
      if (run.name.empty()) error(run.where, i, {}, "the run has no name");
      if (!names.insert(run.name).second) {
        error(run.where, i, {}, fmt::format("run name '{}' is used twice", run.name));
      }
      check_run(i);
    }
    check_campaign_storage();
    return std::move(report_);
  }

 private:
  void add(Severity s, SourcePos where, std::optional<std::size_t> run,
           std::optional<std::size_t> phase, std::string message) {
    Finding f;
    f.severity = s;
    f.where = where;
    f.place = format_place(c_.source_file, where);
    f.run = run;
    f.phase = phase;
    if (run && *run < c_.runs.size()) {
      f.context = fmt::format("run '{}'", c_.runs[*run].name);
      if (phase) f.context += fmt::format(" phase {}", *phase + 1);
    }
    f.message = std::move(message);
    report_.findings.push_back(std::move(f));
  }
  void error(SourcePos w, std::optional<std::size_t> r, std::optional<std::size_t> p,
             std::string m) {
    add(Severity::kError, w, r, p, std::move(m));
  }
  void warning(SourcePos w, std::optional<std::size_t> r, std::optional<std::size_t> p,
               std::string m) {
    add(Severity::kWarning, w, r, p, std::move(m));
  }

  bool accel_ok() const {
    const double a = c_.rig.table_accel_dps2;
    return std::isfinite(a) && a >= kMinAccelDps2 && a <= kMaxAccelDps2;
  }

  void check_stage() {
    const double a = c_.rig.table_accel_dps2;
    const SourcePos at = c_.where("rig.table_accel_dps2");
    if (!std::isfinite(a) || a <= 0.0) {
      error(at, {}, {}, fmt::format("rig.table_accel_dps2 = {:g} °/s² must be > 0", a));
    } else if (a < kMinAccelDps2 || a > kMaxAccelDps2) {
      error(at, {}, {},
            fmt::format("rig.table_accel_dps2 = {:g} °/s² is outside the plausible {:g}…{:g} °/s²",
                        a, kMinAccelDps2, kMaxAccelDps2));
    }
    if (!o_.stage) {
      warning({}, {}, {},
              "the stage's limits are unknown: rates and accelerations are not checked against "
              "the turntable (give --rig rig.toml with [turntable] max_speed_dps and "
              "max_accel_dps2, or check against the device)");
      return;
    }
    if (limited(o_.stage->max_accel_dps2) && a > o_.stage->max_accel_dps2) {
      error(at, {}, {},
            fmt::format("rig.table_accel_dps2 = {:g} °/s² exceeds the stage's maximum "
                        "acceleration {:g} °/s²",
                        a, o_.stage->max_accel_dps2));
    }
  }

  void check_allowed(std::string_view key, double value, std::span<const double> allowed,
                     std::string_view unit) {
    if (one_of(value, allowed)) return;
    error(c_.where(fmt::format("rig.sensor.{}", key)), {}, {},
          fmt::format("rig.sensor.{} = {:g} {} is not a BNO055 setting; allowed: {}", key, value,
                      unit, list(allowed)));
  }

  void check_rate(std::string_view key, double value, double min, double max) {
    if (std::isfinite(value) && value >= min && value <= max) return;
    error(c_.where(fmt::format("rig.sensor.{}", key)), {}, {},
          fmt::format("rig.sensor.{} = {:g} Hz is outside {:g}…{:g} Hz", key, value, min, max));
  }

  void check_sensor() {
    const SensorConfig& s = c_.rig.sensor;
    check_allowed("gyro_range_dps", s.gyro_range_dps, kGyroRangesDps, "°/s");
    check_allowed("gyro_bandwidth_hz", s.gyro_bandwidth_hz, kGyroBandwidthsHz, "Hz");
    check_allowed("acc_range_g", s.acc_range_g, kAccRangesG, "g");
    check_allowed("acc_bandwidth_hz", s.acc_bandwidth_hz, kAccBandwidthsHz, "Hz");
    check_allowed("mag_output_rate_hz", s.mag_output_rate_hz, kMagOutputRatesHz, "Hz");
    check_rate("imu_rate_hz", s.imu_rate_hz, 1.0, 1000.0);
    check_rate("mag_read_rate_hz", s.mag_read_rate_hz, 1.0, 1000.0);
    check_rate("temperature_rate_hz", s.temperature_rate_hz, 0.0, 100.0);
    if (std::isfinite(s.mag_read_rate_hz) && s.mag_read_rate_hz < s.mag_output_rate_hz) {
      warning(c_.where("rig.sensor.mag_read_rate_hz"), {}, {},
              fmt::format("the firmware reads the magnetometer at {:g} Hz, slower than its "
                          "{:g} Hz output: samples are lost",
                          s.mag_read_rate_hz, s.mag_output_rate_hz));
    }
    std::string missing;
    if (!has_gyro(s.mode)) missing += " gyro";
    if (!has_acc(s.mode)) missing += " accelerometer";
    if (!has_mag(s.mode)) missing += " magnetometer";
    if (!missing.empty()) {
      warning(c_.where("rig.sensor.mode"), {}, {},
              fmt::format("sensor mode {} records no{}: the estimators need all three sensors",
                          to_string(s.mode), missing));
    }
  }

  Mounting mounting() const {
    return effective_mounting(c_.rig, o_.rig_mounting.value_or(Mounting{}));
  }

  bool radius_ok() const {
    const double r = mounting().radius_m;
    return std::isfinite(r) && r >= 0.0 && r <= kMaxRadiusM;
  }

  void check_mounting() {
    const Mounting m = mounting();
    if (!radius_ok()) {
      error(c_.where("rig.mounting_radius_m"), {}, {},
            fmt::format("mounting radius {:g} m must be within 0…{:g} m", m.radius_m, kMaxRadiusM));
    }
    const MountingOrientation& o = m.orientation;
    if (!std::isfinite(o.roll_deg) || !std::isfinite(o.pitch_deg) || !std::isfinite(o.yaw_deg)) {
      error(c_.where("rig.mounting_orientation"), {}, {}, "mounting angles must be finite");
    }
    if (!o_.rig_mounting) return;
    if (c_.rig.mounting_radius_m && *c_.rig.mounting_radius_m != o_.rig_mounting->radius_m) {
      warning(c_.where("rig.mounting_radius_m"), {}, {},
              fmt::format("the campaign asks for a mounting radius of {:g} m but the rig "
                          "configuration says {:g} m; the campaign's value is used",
                          *c_.rig.mounting_radius_m, o_.rig_mounting->radius_m));
    }
    if (c_.rig.mounting_orientation &&
        !(*c_.rig.mounting_orientation == o_.rig_mounting->orientation)) {
      warning(c_.where("rig.mounting_orientation"), {}, {},
              "the campaign's mounting orientation differs from the rig configuration's; the "
              "campaign's is used");
    }
  }

  void check_policy() {
    const FailurePolicy& p = c_.on_failure;
    if (p.action != FailureAction::kRetry) return;
    if (p.retries < 0 || p.retries > 100) {
      error(c_.where("on_failure.retries"), {}, {},
            fmt::format("on_failure.retries = {} is outside 0…100", p.retries));
    } else if (p.retries > 10) {
      warning(
          c_.where("on_failure.retries"), {}, {},
          fmt::format("a failing run is retried {} times before the campaign moves on", p.retries));
    }
    if (p.when_exhausted == FailureAction::kRetry) {
      error(c_.where("on_failure.then"), {}, {},
            "on_failure.then must be skip or stop: retrying without end would loop on a run "
            "that keeps failing");
    }
  }

  // Returns true when the phase's values allow a timeline.
  bool check_phase(std::size_t r, std::size_t i) {
    const Run& run = c_.runs[r];
    const Phase& p = run.phases[i];
    switch (p.kind) {
      case Phase::Kind::kRest:
      case Phase::Kind::kStatic: {
        const bool is_static = p.kind == Phase::Kind::kStatic;
        const double d = p.duration_s;
        if (!std::isfinite(d) || d < 0.0) {
          error(
              p.amount_where, r, i,
              fmt::format("{} duration {:g} s is negative or not a number", kind_name(p.kind), d));
          return false;
        }
        if (d > kMaxDurationS) {
          error(p.amount_where, r, i,
                fmt::format("{} duration {:g} s is implausibly long (more than {:g} s)",
                            kind_name(p.kind), d, kMaxDurationS));
        } else if (d == 0.0) {
          if (is_static) {
            error(p.amount_where, r, i, "a static record of zero length records nothing");
          } else {
            warning(p.amount_where, r, i, "a rest of 0 s does nothing");
          }
        }
        return true;
      }
      case Phase::Kind::kRestUntilEnd:
        if (i + 1 != run.phases.size()) {
          error(p.where, r, i, "rest_until_end must be the last phase");
          return false;
        }
        if (!run.record_length_s) {
          error(p.where, r, i, "rest_until_end needs the run's record_length_s");
          return false;
        }
        return true;
      case Phase::Kind::kRotateFor:
      case Phase::Kind::kRotateRevolutions:
        return check_rotation(r, i);
    }
    return false;
  }

  bool check_rotation(std::size_t r, std::size_t i) {
    const Phase& p = c_.runs[r].phases[i];
    bool ok = true;
    const double rate = std::abs(p.rate_dps);
    if (!std::isfinite(p.rate_dps) || p.rate_dps == 0.0) {
      error(
          p.rate_where, r, i,
          fmt::format("rate_dps = {:g} °/s: a rotation needs a finite, non-zero rate", p.rate_dps));
      ok = false;
    } else if (rate > kMaxRateDps || rate < kMinRateDps) {
      error(p.rate_where, r, i,
            fmt::format("rate_dps = {:g} °/s is outside the plausible {:g}…{:g} °/s", p.rate_dps,
                        kMinRateDps, kMaxRateDps));
      ok = false;
    } else {
      if (o_.stage && limited(o_.stage->max_speed_dps) && rate > o_.stage->max_speed_dps) {
        error(p.rate_where, r, i,
              fmt::format("rate_dps = {:g} °/s exceeds the stage's maximum speed {:g} °/s",
                          p.rate_dps, o_.stage->max_speed_dps));
      }
      const double range = c_.rig.sensor.gyro_range_dps;
      if (std::isfinite(range) && range > 0.0) {
        if (rate >= range) {
          error(p.rate_where, r, i,
                fmt::format("rate_dps = {:g} °/s saturates the gyro (range ±{:g} °/s)", p.rate_dps,
                            range));
        } else if (rate > 0.9 * range) {
          warning(p.rate_where, r, i,
                  fmt::format("rate_dps = {:g} °/s is within 10 % of the gyro's range ±{:g} °/s",
                              p.rate_dps, range));
        }
      }
    }
    if (p.kind == Phase::Kind::kRotateFor) {
      if (!std::isfinite(p.duration_s) || p.duration_s <= 0.0) {
        error(p.amount_where, r, i,
              fmt::format("rotation duration {:g} s must be > 0", p.duration_s));
        ok = false;
      } else if (p.duration_s > kMaxDurationS) {
        error(p.amount_where, r, i,
              fmt::format("rotation duration {:g} s is implausibly long", p.duration_s));
      }
    } else {
      if (!std::isfinite(p.revolutions) || p.revolutions <= 0.0) {
        error(p.amount_where, r, i,
              fmt::format("revolutions = {:g} must be > 0 (the direction comes from the sign of "
                          "rate_dps)",
                          p.revolutions));
        ok = false;
      } else if (p.revolutions > kMaxRevolutions) {
        error(p.amount_where, r, i,
              fmt::format("revolutions = {:g} is implausibly many", p.revolutions));
      }
    }
    if (!ok || !accel_ok()) return ok;

    const RotationShape s = rotation_shape_si(p, c_.rig.table_accel_dps2);
    const double peak_dps = s.peak_rate * kRadToDeg;
    if (!s.reaches(std::abs(p.rate_dps) * kDegToRad)) {
      warning(p.amount_where.known() ? p.amount_where : p.where, r, i,
              fmt::format("too short to reach {:g} °/s at {:g} °/s²: the table peaks at {:.4g} "
                          "°/s",
                          rate, c_.rig.table_accel_dps2, peak_dps));
    }
    check_specific_force(r, i, s);
    return ok;
  }

  // Gravity, centripetal ω²r and tangential αr at the sensor, as magnitude (conservative for
  // any mounting) against the accelerometer's range.
  void check_specific_force(std::size_t r, std::size_t i, const RotationShape& s) {
    if (!radius_ok()) return;
    const double range_g = c_.rig.sensor.acc_range_g;
    if (!std::isfinite(range_g) || range_g <= 0.0) return;
    const double radius = mounting().radius_m;
    const double w = s.peak_rate;
    const double alpha = c_.rig.table_accel_dps2 * kDegToRad;
    const double centripetal = w * w * radius;
    const double tangential = alpha * radius;
    const double g = kStandardGravity;
    const double f = std::sqrt(g * g + centripetal * centripetal + tangential * tangential);
    const double range = range_g * kStandardGravity;
    const Phase& p = c_.runs[r].phases[i];
    const std::string what = fmt::format(
        "at r = {:g} m the sensor sees up to {:.3g} m/s² (gravity, centripetal {:.3g}, "
        "tangential {:.3g})",
        radius, f, centripetal, tangential);
    if (f >= range) {
      error(p.rate_where, r, i,
            fmt::format("{}: it saturates the accelerometer (±{:g} g)", what, range_g));
    } else if (f > 0.9 * range) {
      warning(p.rate_where, r, i,
              fmt::format("{}: within 10 % of the accelerometer's range ±{:g} g", what, range_g));
    }
  }

  void check_run(std::size_t r) {
    const Run& run = c_.runs[r];
    if (run.phases.empty()) {
      error(run.where, r, {}, "the run has no phases");
      return;
    }
    bool computable = accel_ok();
    if (run.record_length_s) {
      const double len = *run.record_length_s;
      if (!std::isfinite(len) || len <= 0.0) {
        error(run.record_length_where, r, {},
              fmt::format("record_length_s = {:g} s must be > 0", len));
        computable = false;
      } else if (len > kMaxDurationS) {
        error(run.record_length_where, r, {},
              fmt::format("record_length_s = {:g} s is implausibly long", len));
      }
    }
    for (std::size_t i = 0; i < run.phases.size(); ++i) {
      computable = check_phase(r, i) && computable;
    }
    if (!computable) return;
    RunTiming t;
    try {
      t = build_run_timing(c_, r);
    } catch (const std::invalid_argument&) {
      return;  // already reported above
    }
    check_fit(r, t);
    check_bias_window(r, t);
    check_run_storage(r, t);
    record_s_total_ += t.record_s;
  }

  void check_fit(std::size_t r, const RunTiming& t) {
    const Run& run = c_.runs[r];
    if (!run.record_length_s) return;
    const double len = *run.record_length_s;
    for (const PhaseTiming& pt : t.phases) {
      if (pt.end_s <= len + 1e-9) continue;
      const Phase& p = run.phases[pt.index];
      const std::string end = fmt::format(
          "ends at {:.4g} s, after the record ends at {:g} s (record_length_s{})", pt.end_s, len,
          run.record_length_where.known()
              ? " at " + format_place(c_.source_file, run.record_length_where)
              : std::string());
      if (p.kind == Phase::Kind::kRotateRevolutions) {
        error(
            p.amount_where, r, pt.index,
            fmt::format("{:g} revolutions at {:g} °/s take {:.4g} s (ramps at {:g} °/s² "
                        "included) and the rotation {}",
                        p.revolutions, p.rate_dps, pt.duration_s(), c_.rig.table_accel_dps2, end));
      } else {
        error(p.amount_where.known() ? p.amount_where : p.where, r, pt.index,
              fmt::format("{} {}", describe(p), end));
      }
      return;  // later phases overflow as a consequence
    }
  }

  void check_bias_window(std::size_t r, const RunTiming& t) {
    if (!t.has_motion || t.motion_start_s >= o_.bias_window_s) return;
    const Run& run = c_.runs[r];
    std::size_t first = 0;
    while (first < run.phases.size() && !run.phases[first].is_rotation()) ++first;
    warning(run.phases[first].where, r, first,
            fmt::format("motion starts at {:g} s: the paper's initialisation averages the gyro "
                        "over the first {:g} s at rest, so its bias estimate includes motion",
                        t.motion_start_s, o_.bias_window_s));
  }

  void check_run_storage(std::size_t r, const RunTiming& t) {
    if (!o_.module) return;
    const double bytes = o_.module->rate_for(c_.rig.sensor) * t.record_s;
    const auto free = static_cast<double>(o_.module->free_bytes);
    if (bytes > free) {
      error(c_.runs[r].where, r, {},
            fmt::format("the run records about {} ({:.0f} s), more than the module's {} free",
                        megabytes(bytes), t.record_s, megabytes(free)));
    }
  }

  void check_campaign_storage() {
    if (!o_.module) return;
    const double free = static_cast<double>(o_.module->free_bytes);
    const double total = o_.module->rate_for(c_.rig.sensor) * record_s_total_;
    if (std::isfinite(total) && total > free) {
      warning({}, {}, {},
              fmt::format("the campaign records about {} in total, more than the module's {} "
                          "free: each recording must be deleted after its download",
                          megabytes(total), megabytes(free)));
    }
  }

  const Campaign& c_;
  const ValidationOptions& o_;
  ValidationReport report_;
  double record_s_total_ = 0.0;  // over the runs whose timeline is defined
};

}  // namespace

std::string_view to_string(Severity severity) {
  return severity == Severity::kError ? "error" : "warning";
}

std::string to_string(const Finding& f) {
  std::string out;
  if (!f.place.empty()) out += f.place + ": ";
  out += std::string(to_string(f.severity)) + ": ";
  if (!f.context.empty()) out += f.context + ": ";
  out += f.message;
  return out;
}

std::size_t ValidationReport::errors() const {
  return static_cast<std::size_t>(
      std::count_if(findings.begin(), findings.end(),
                    [](const Finding& f) { return f.severity == Severity::kError; }));
}

std::size_t ValidationReport::warnings() const {
  return findings.size() - errors();
}

ValidationReport validate(const Campaign& campaign, const ValidationOptions& options) {
  return Validator(campaign, options).run();
}

}  // namespace imurig::seq
