#include "rig/devices/turntable/zaber_errors.hpp"

#include <algorithm>
#include <array>

namespace imurig::rig::zaber {
namespace {

using C = StageCondition;
using S = WarningSeverity;

constexpr std::array<FlagInfo, 19> kFlags{{
    {"FD", S::kFault, C::kOverheat, "driver disabled (overheating)", 0},
    {"FQ", S::kFault, C::kEncoderError, "encoder read error", 1},
    {"FS", S::kFault, C::kStall, "stall detected, the axis stopped itself", 2},
    {"FT", S::kFault, C::kOtherFault, "lockstep twist exceeded", 3},
    {"FB", S::kFault, C::kOtherFault, "streamed-motion precondition failed", 4},
    {"FP", S::kFault, C::kOtherFault, "path deviation", 5},
    {"FE", S::kFault, C::kOtherFault, "limit sensor fault", 6},
    {"WH", S::kWarning, C::kOtherFault, "not homed (calibration disabled)", 7},
    {"WL", S::kWarning, C::kUnexpectedLimit, "move ended by an unexpected limit", 8},
    {"WP", S::kWarning, C::kOtherFault, "invalid calibration type", 9},
    {"WV", S::kWarning, C::kSupplyVoltage, "supply voltage out of range", 10},
    {"WT", S::kWarning, C::kTemperature, "controller temperature high", 11},
    {"WM", S::kWarning, C::kDisplaced, "displaced while stationary", 12},
    {"WR", S::kWarning, C::kNotHomed, "no reference position (not homed)", 13},
    {"NC", S::kNotice, C::kOtherNotice, "manual (knob) control", 14},
    {"NI", S::kNotice, C::kInterrupted, "movement interrupted by another movement or a stop", 15},
    {"ND", S::kNotice, C::kOtherNotice, "stream discontinuity", 16},
    {"NU", S::kNotice, C::kOtherNotice, "setting update or reset pending", 17},
    {"NJ", S::kNotice, C::kOtherNotice, "joystick calibrating", 18},
}};

struct ReasonInfo {
  RejectReason reason;
  std::string_view code;
  std::string_view meaning;
};

constexpr std::array<ReasonInfo, 11> kReasons{{
    {RejectReason::kAgain, "AGAIN", "the device could not process it now; send it again"},
    {RejectReason::kBadAxis, "BADAXIS", "no such axis"},
    {RejectReason::kBadCommand, "BADCOMMAND", "unknown command"},
    {RejectReason::kBadData, "BADDATA", "wrong or out of range data"},
    {RejectReason::kBadMessageId, "BADMESSAGEID", "message id outside 0..99"},
    {RejectReason::kDeviceOnly, "DEVICEONLY", "a device-scope command sent to an axis"},
    {RejectReason::kFull, "FULL", "buffer full"},
    {RejectReason::kLockstep, "LOCKSTEP", "the axis is in a lockstep group"},
    {RejectReason::kNoAccess, "NOACCESS", "access level too low"},
    {RejectReason::kParked, "PARKED", "the axis is parked"},
    {RejectReason::kStatusBusy, "STATUSBUSY", "the device's state does not allow it now"},
}};

}  // namespace

RejectReason parse_reject_reason(std::string_view text) noexcept {
  for (const ReasonInfo& r : kReasons) {
    if (r.code == text) return r.reason;
  }
  return RejectReason::kUnknown;
}

std::string_view reject_reason_code(RejectReason reason) noexcept {
  for (const ReasonInfo& r : kReasons) {
    if (r.reason == reason) return r.code;
  }
  return "UNKNOWN";
}

std::string_view reject_reason_meaning(RejectReason reason) noexcept {
  for (const ReasonInfo& r : kReasons) {
    if (r.reason == reason) return r.meaning;
  }
  return "a reason this driver does not know";
}

std::span<const FlagInfo> known_flags() noexcept {
  return kFlags;
}

const FlagInfo* find_flag(std::string_view code) noexcept {
  const auto it =
      std::find_if(kFlags.begin(), kFlags.end(), [&](const FlagInfo& f) { return f.code == code; });
  return it == kFlags.end() ? nullptr : &*it;
}

StageWarning describe_flag(std::string_view code) {
  StageWarning w;
  w.code = std::string(code);
  if (const FlagInfo* f = find_flag(code)) {
    w.severity = f->severity;
    w.condition = f->condition;
    w.meaning = std::string(f->meaning);
    return w;
  }
  const char kind = code.empty() ? 'N' : code.front();
  if (kind == 'F') {
    w.severity = S::kFault;
    w.condition = C::kOtherFault;
    w.meaning = "unknown fault";
  } else if (kind == 'W') {
    w.severity = S::kWarning;
    w.condition = C::kOtherFault;
    w.meaning = "unknown warning";
  } else {
    w.severity = S::kNotice;
    w.condition = C::kOtherNotice;
    w.meaning = "unknown notice";
  }
  return w;
}

StageWarnings describe_flags(std::span<const std::string> codes) {
  StageWarnings out;
  for (const std::string& c : codes) out.active.push_back(describe_flag(c));
  std::stable_sort(out.active.begin(), out.active.end(),
                   [](const StageWarning& a, const StageWarning& b) {
                     return flag_priority(a.code) < flag_priority(b.code);
                   });
  return out;
}

int flag_priority(std::string_view code) noexcept {
  if (const FlagInfo* f = find_flag(code)) return f->priority;
  // Unknown: after the known flags of the same class (F before W before N).
  const char kind = code.empty() ? 'N' : code.front();
  if (kind == 'F') return 6;
  if (kind == 'W') return 13;
  return 100;
}

std::optional<TurntableErrc> run_stopping_error(std::string_view code) noexcept {
  if (code == "--" || code.empty()) return std::nullopt;
  if (code == "FS") return TurntableErrc::kStalled;
  if (code == "FD") return TurntableErrc::kDriverDisabled;
  if (code == "FQ") return TurntableErrc::kEncoderError;
  if (code == "WV") return TurntableErrc::kSupplyVoltage;
  if (code == "WT") return TurntableErrc::kOverTemperature;
  if (code == "WL") return TurntableErrc::kUnexpectedLimit;
  if (code == "WM") return TurntableErrc::kDisplaced;
  if (code == "WR") return std::nullopt;
  const StageWarning w = describe_flag(code);
  if (w.severity == S::kNotice) return std::nullopt;
  return TurntableErrc::kFault;
}

bool stops_by_itself(std::string_view code) noexcept {
  return code == "FS" || code == "FD" || code == "FQ" || code == "FT" || code == "FE";
}

}  // namespace imurig::rig::zaber
