// The turntable section of a rig configuration file: the stage's degrees per microstep come from
// the rig configuration (docs/turntable.md, "Rig configuration"), with a documented default,
// because a wrong value scales every angle and rate. YAML, read with yaml-cpp:
//
//   turntable:
//     port: serial:///dev/ttyUSB0?baud=115200   # connection string (docs/transport.md)
//     device: 1
//     axis: 1
//     degrees_per_microstep: 0.000234375        # from the stage's data sheet (default: X-RSW60)
//     resolution: 64                            # microsteps per step the value above refers to
//     position_cycle_microsteps: 0
//     max_rate_dps: 0                           # rig limits beyond the device's (0: none)
//     max_accel_dps2: 0
//     reply_timeout_ms: 200
//     max_attempts: 3
//     checksums: true
//     alerts: true
//     require_home: false
//
// Every key is optional (missing keys keep DriverConfig's defaults); an unknown key, a value of
// the wrong type or out of range throws std::invalid_argument naming the file, line and key.
#pragma once

#include <filesystem>
#include <string>
#include <string_view>

#include "rig/devices/turntable/zaber_driver.hpp"

namespace imurig::rig::zaber {

struct TurntableConfig {
  std::string port;  // empty: not given
  DriverConfig driver;
};

// `text` is the file's contents; `origin` names it in messages.
TurntableConfig parse_turntable_config(std::string_view text, const std::string& origin);
TurntableConfig load_turntable_config(const std::filesystem::path& file);

}  // namespace imurig::rig::zaber
