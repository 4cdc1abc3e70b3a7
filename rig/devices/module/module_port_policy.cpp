#include "rig/devices/module/module_port_policy.hpp"

#include <fmt/format.h>

namespace imurig::rig::module {

std::optional<std::string> module_port_refusal(const std::string& path,
                                               const std::vector<PortInfo>& ports,
                                               bool recording_may_run) {
  for (const auto& port : ports) {
    if (port.path != path) continue;
    const auto known = classify(port);
    if (!known || known->role != DeviceRole::kModuleProgramming || !recording_may_run) {
      return std::nullopt;
    }
    std::string native = "the native USB port (2341:003e)";
    for (const auto& other : ports) {
      const auto k = classify(other);
      if (k && k->role == DeviceRole::kModuleLink) native = other.path + " (native USB, 2341:003e)";
    }
    return fmt::format(
        "{} is the Arduino Due's programming port: opening it resets the board, which would end "
        "a running recording and lose its unflushed data. Use {} instead (or pass --allow-reset "
        "if no recording can be running)",
        path, native);
  }
  return std::nullopt;
}

}  // namespace imurig::rig::module
