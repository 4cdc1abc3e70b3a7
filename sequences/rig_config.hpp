// The rig configuration file (rig.toml): which ports reach the turntable and the module, the
// stage's scale and limits, and how the module is mounted. Format and keys: sequences/README.md.
// Errors throw ParseError naming file, line and column, like the sequence parser's.
#pragma once

#include <cstdint>
#include <filesystem>
#include <optional>
#include <string>
#include <string_view>

#include "sequences/mounting.hpp"
#include "sequences/port_url.hpp"
#include "sequences/sequence_validator.hpp"

namespace imurig::seq {

/// A typical Zaber rotary stage: 1 536 000 microsteps per turn (docs/turntable.md, "Units"). Check
/// the stage's data sheet: a wrong value scales every angle and rate.
inline constexpr double kDefaultDegreesPerMicrostep = 0.000234375;

struct TurntableConfig {
  std::optional<PortUrl> port;  // absent: no turntable configured
  int device = 1;               // Zaber device address, 1…99
  int axis = 1;                 // axis number, 1…9
  double degrees_per_microstep = kDefaultDegreesPerMicrostep;
  std::optional<StageLimits> limits;  // for offline validation (`rig plan --rig`)
  // Optional device settings (docs/turntable.md, "Older firmware"): reply checksums
  // (`set comm.checksum 1`) and alerts (`set comm.alert 1`). Absent: the driver's default (on,
  // with an automatic fallback when the firmware does not know them).
  std::optional<bool> checksums;
  std::optional<bool> alerts;
};

struct ModuleConfig {
  std::optional<PortUrl> port;              // absent: no module configured
  std::optional<std::uint64_t> free_bytes;  // for offline validation of the storage
};

struct RigConfig {
  TurntableConfig turntable;
  ModuleConfig module;
  Mounting mounting;  // the paper's defaults unless [mounting] says otherwise
  std::string source_file;

  bool has_hardware() const { return turntable.port.has_value() || module.port.has_value(); }
};

RigConfig parse_rig_config_file(const std::filesystem::path& path);
RigConfig parse_rig_config_string(std::string_view text, std::string file_name = "<string>");

/// What the rig configuration knows for offline validation: stage limits, the module's free
/// storage, the mounting.
ValidationOptions offline_validation_options(const RigConfig& rig);

}  // namespace imurig::seq
