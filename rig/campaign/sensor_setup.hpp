// A campaign's sensor settings (sequences/, in the file's units) as the module's register codes
// (firmware-protocol/sensor_config.hpp): the one place where "500 °/s" becomes GyrRange::k500.
#pragma once

#include "firmware-protocol/sensor_config.hpp"
#include "sequences/sensor_config.hpp"

namespace imurig::campaign {

/// Throws std::invalid_argument naming the field when a value has no register code (the
/// sequence validator reports those earlier, with the file position).
fw::SensorConfig to_module_config(const seq::SensorConfig& sensor);

}  // namespace imurig::campaign
