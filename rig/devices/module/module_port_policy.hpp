// Which serial port the module client may open. The Arduino Due's programming port (USB 2341:003d,
// the ATmega16U2 bridge) resets the SAM3X on every open, which ends a running recording mid-block
// (docs/module-hardware.md, "The two USB serial ports"); the native USB port (2341:003e) does not.
// So the client refuses the programming port while a recording may be running, and says why.
#pragma once

#include <optional>
#include <string>
#include <vector>

#include "rig/transport/known_devices.hpp"

namespace imurig::rig::module {

// Why opening `path` is refused, or nullopt if it may be opened. `ports` is the discovery listing
// (port_discovery.hpp) used to recognise the port; an unlisted path (a pty, a port without USB
// information) is allowed.
std::optional<std::string> module_port_refusal(const std::string& path,
                                               const std::vector<PortInfo>& ports,
                                               bool recording_may_run);

}  // namespace imurig::rig::module
