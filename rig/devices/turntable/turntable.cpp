#include "rig/devices/turntable/turntable.hpp"

#include <algorithm>
#include <cmath>

namespace imurig::rig {
namespace {

class TurntableCategory final : public std::error_category {
 public:
  const char* name() const noexcept override { return "turntable"; }
  std::string message(int value) const override {
    switch (static_cast<TurntableErrc>(value)) {
      case TurntableErrc::kTimeout:
        return "no valid reply from the turntable";
      case TurntableErrc::kTransport:
        return "turntable link failed";
      case TurntableErrc::kRejected:
        return "turntable rejected the command";
      case TurntableErrc::kLimitExceeded:
        return "above the turntable's limit";
      case TurntableErrc::kInvalidArgument:
        return "invalid turntable argument";
      case TurntableErrc::kNotHomed:
        return "turntable not homed";
      case TurntableErrc::kStalled:
        return "turntable stalled";
      case TurntableErrc::kDriverDisabled:
        return "turntable driver disabled (overheating)";
      case TurntableErrc::kEncoderError:
        return "turntable encoder error";
      case TurntableErrc::kFault:
        return "turntable fault";
      case TurntableErrc::kSupplyVoltage:
        return "turntable supply voltage out of range";
      case TurntableErrc::kOverTemperature:
        return "turntable temperature high";
      case TurntableErrc::kUnexpectedLimit:
        return "turntable move ended at a limit";
      case TurntableErrc::kDisplaced:
        return "turntable displaced while stationary";
      case TurntableErrc::kMoveStateUnknown:
        return "turntable move state unknown";
      case TurntableErrc::kBadReply:
        return "turntable reply makes no sense";
      case TurntableErrc::kPositionMismatch:
        return "turntable move ended off its target";
    }
    return "unknown turntable error";
  }
};

// Signed distance travelled after `t` seconds of a move from rest towards `distance` (signed)
// at |rate|, ramping at |accel| (0: instantaneous), ending at rest exactly at `distance`.
double trapezoid_from_rest(double t, double distance, double rate, double accel) {
  if (t <= 0.0 || distance == 0.0 || rate == 0.0) return 0.0;
  const double sign = distance > 0.0 ? 1.0 : -1.0;
  const double d = std::abs(distance);
  const double v = std::abs(rate);
  if (accel <= 0.0) return sign * std::min(d, v * t);
  // Peak rate: the cruise rate, or lower for a triangle (d < v²/a).
  const double peak = std::min(v, std::sqrt(d * accel));
  const double ramp = peak / accel;
  const double cruise = (d - peak * ramp) / peak;
  double s;
  if (t < ramp) {
    s = 0.5 * accel * t * t;
  } else if (t < ramp + cruise) {
    s = 0.5 * peak * ramp + peak * (t - ramp);
  } else if (t < 2.0 * ramp + cruise) {
    const double left = 2.0 * ramp + cruise - t;
    s = d - 0.5 * accel * left * left;
  } else {
    s = d;
  }
  return sign * s;
}

}  // namespace

const std::error_category& turntable_category() noexcept {
  static const TurntableCategory category;
  return category;
}

std::error_code make_error_code(TurntableErrc e) noexcept {
  return {static_cast<int>(e), turntable_category()};
}

TurntableError make_turntable_error(TurntableErrc code, std::string message) {
  return TurntableError{make_error_code(code), std::move(message)};
}

bool StageWarnings::has(std::string_view code) const noexcept {
  return std::any_of(active.begin(), active.end(),
                     [&](const StageWarning& w) { return w.code == code; });
}

bool StageWarnings::has(StageCondition condition) const noexcept {
  return std::any_of(active.begin(), active.end(),
                     [&](const StageWarning& w) { return w.condition == condition; });
}

bool StageWarnings::has_fault() const noexcept {
  return std::any_of(active.begin(), active.end(),
                     [](const StageWarning& w) { return w.severity == WarningSeverity::kFault; });
}

std::string StageWarnings::summary() const {
  if (active.empty()) return "none";
  std::string out;
  for (const StageWarning& w : active) {
    if (!out.empty()) out += ", ";
    out += w.code + " (" + w.meaning + ")";
  }
  return out;
}

std::optional<double> CommandedMotion::expected_degrees(RigClock::time_point t) const {
  if (!from_rest) return std::nullopt;
  const double dt = std::chrono::duration<double>(t - t_start).count();
  switch (kind) {
    case Kind::kRelative:
      return start_degrees + trapezoid_from_rest(dt, distance_degrees, rate_dps, accel_dps2);
    case Kind::kVelocity: {
      if (dt <= 0.0) return start_degrees;
      const double a = std::abs(accel_dps2);
      if (a <= 0.0) return start_degrees + rate_dps * dt;
      const double ramp = std::abs(rate_dps) / a;
      const double sign = rate_dps >= 0.0 ? 1.0 : -1.0;
      if (dt < ramp) return start_degrees + sign * 0.5 * a * dt * dt;
      return start_degrees + sign * 0.5 * a * ramp * ramp + rate_dps * (dt - ramp);
    }
    case Kind::kNone:
    case Kind::kHome:
    case Kind::kStop:
      return std::nullopt;
  }
  return std::nullopt;
}

}  // namespace imurig::rig
