#include "sequences/sequence.hpp"

#include <algorithm>

#include <fmt/format.h>

namespace imurig::seq {

Mounting effective_mounting(const RigSettings& rig, const Mounting& fallback) {
  Mounting m = fallback;
  if (rig.mounting_radius_m) m.radius_m = *rig.mounting_radius_m;
  if (rig.mounting_orientation) m.orientation = *rig.mounting_orientation;
  return m;
}

std::string_view to_string(FailureAction action) {
  switch (action) {
    case FailureAction::kRetry:
      return "retry";
    case FailureAction::kSkip:
      return "skip";
    case FailureAction::kStop:
      return "stop";
  }
  return "?";
}

Phase Phase::rest(double duration_s) {
  Phase p;
  p.kind = Kind::kRest;
  p.duration_s = duration_s;
  return p;
}

Phase Phase::rotate_for(double rate_dps, double duration_s) {
  Phase p;
  p.kind = Kind::kRotateFor;
  p.rate_dps = rate_dps;
  p.duration_s = duration_s;
  return p;
}

Phase Phase::rotate_revolutions(double rate_dps, double revolutions) {
  Phase p;
  p.kind = Kind::kRotateRevolutions;
  p.rate_dps = rate_dps;
  p.revolutions = revolutions;
  return p;
}

Phase Phase::rest_until_end() {
  Phase p;
  p.kind = Kind::kRestUntilEnd;
  return p;
}

Phase Phase::static_hours(double hours) {
  Phase p;
  p.kind = Kind::kStatic;
  p.duration_s = hours * 3600.0;
  return p;
}

std::string_view kind_name(Phase::Kind kind) {
  switch (kind) {
    case Phase::Kind::kRest:
      return "rest";
    case Phase::Kind::kRotateFor:
    case Phase::Kind::kRotateRevolutions:
      return "rotate";
    case Phase::Kind::kRestUntilEnd:
      return "rest_until_end";
    case Phase::Kind::kStatic:
      return "static";
  }
  return "?";
}

std::string describe(const Phase& p) {
  switch (p.kind) {
    case Phase::Kind::kRest:
      return fmt::format("rest {:g} s", p.duration_s);
    case Phase::Kind::kRotateFor:
      return fmt::format("rotate {:g} °/s for {:g} s", p.rate_dps, p.duration_s);
    case Phase::Kind::kRotateRevolutions:
      return fmt::format("rotate {:g} °/s × {:g} rev", p.rate_dps, p.revolutions);
    case Phase::Kind::kRestUntilEnd:
      return "rest until the record ends";
    case Phase::Kind::kStatic:
      return fmt::format("static {:g} h", p.duration_s / 3600.0);
  }
  return "?";
}

bool Run::has_motion() const {
  return std::any_of(phases.begin(), phases.end(), [](const Phase& p) { return p.is_rotation(); });
}

bool Run::is_static() const {
  return !has_motion() && std::any_of(phases.begin(), phases.end(), [](const Phase& p) {
    return p.kind == Phase::Kind::kStatic;
  });
}

SourcePos Campaign::where(std::string_view setting) const {
  const auto it = setting_pos.find(setting);
  return it == setting_pos.end() ? SourcePos{} : it->second;
}

}  // namespace imurig::seq
