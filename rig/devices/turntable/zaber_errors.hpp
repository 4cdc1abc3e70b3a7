// Zaber ASCII reject reasons and warning flags as typed values (docs/turntable.md,
// "The Zaber ASCII protocol"), and their mapping onto the protocol-neutral turntable errors and
// conditions of turntable.hpp.
#pragma once

#include <optional>
#include <span>
#include <string>
#include <string_view>
#include <system_error>

#include "rig/devices/turntable/turntable.hpp"

namespace imurig::rig::zaber {

enum class RejectReason {
  kAgain,
  kBadAxis,
  kBadCommand,
  kBadData,
  kBadMessageId,
  kDeviceOnly,
  kFull,
  kLockstep,
  kNoAccess,
  kParked,
  kStatusBusy,
  kUnknown,  // a reason this list does not know (newer firmware)
};

RejectReason parse_reject_reason(std::string_view text) noexcept;
std::string_view reject_reason_code(RejectReason reason) noexcept;     // "BADDATA"
std::string_view reject_reason_meaning(RejectReason reason) noexcept;  // "wrong or out of range"

struct FlagInfo {
  std::string_view code;
  WarningSeverity severity;
  StageCondition condition;
  std::string_view meaning;
  int priority;  // 0 = highest (FD), in the protocol's priority order
};

// The flags of the protocol (docs/turntable.md, "The Zaber ASCII protocol"), highest priority
// first.
std::span<const FlagInfo> known_flags() noexcept;
const FlagInfo* find_flag(std::string_view code) noexcept;

// Any two-letter flag as a StageWarning; an unknown flag is classified by its first letter
// (F fault, W warning, N notice), so a newer firmware's fault is never taken for a notice.
StageWarning describe_flag(std::string_view code);
StageWarnings describe_flags(std::span<const std::string> codes);

// Priority of a flag for ordering (unknown flags after the known ones of their severity class).
int flag_priority(std::string_view code) noexcept;

// The turntable error a flag raises while a motion runs, or nullopt for flags that do not stop a
// run: notices (NI from our own stop, NU, ND, NC, NJ) and WR (handled by the homing policy).
std::optional<TurntableErrc> run_stopping_error(std::string_view code) noexcept;

// True for faults after which the axis has stopped by itself (FS, FD, FQ, FT, FE).
bool stops_by_itself(std::string_view code) noexcept;

}  // namespace imurig::rig::zaber
