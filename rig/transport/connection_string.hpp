// Connection strings: which byte stream a device driver talks through (the grammar is in
// docs/transport.md, "Connection strings").
//
//   serial:///dev/ttyACM0?baud=115200&data=8&parity=none&stop=1&flow=none&dtr=1
//   /dev/ttyUSB0                      shorthand for serial:///dev/ttyUSB0 (same query keys)
//   usb:2341:003e?serial=ABC123       the port with this USB VID:PID (and serial number), found by
//                                     discovery at open time; takes the serial keys too
//   sim:  sim:module  sim:zaber?seed=7   an in-process simulator; its options are passed through
//
// Parsing is strict: an unknown scheme or key, a repeated key, or a bad value throws
// std::invalid_argument naming the key and the whole string. Turning a SimTarget into a simulator
// is the simulators' business (they check their own option keys); this file gives the parse and,
// with serial_stream.hpp, open_serial(loop, serial_settings(target)).
#pragma once

#include <optional>
#include <string>
#include <string_view>
#include <utility>
#include <variant>
#include <vector>

#include "rig/transport/known_devices.hpp"
#include "rig/transport/serial_settings.hpp"

namespace imurig::rig {

struct SerialTarget {
  SerialSettings settings;
  friend bool operator==(const SerialTarget&, const SerialTarget&) = default;
};

struct UsbTarget {
  VidPid id;
  std::string serial_number;  // empty: any serial number
  SerialSettings settings;    // line settings; path empty until resolved
  friend bool operator==(const UsbTarget&, const UsbTarget&) = default;
};

struct SimTarget {
  std::string name;                                          // empty for plain "sim:"
  std::vector<std::pair<std::string, std::string>> options;  // in the order given, unchecked
  std::optional<std::string> option(std::string_view key) const;
  friend bool operator==(const SimTarget&, const SimTarget&) = default;
};

using ConnectionTarget = std::variant<SerialTarget, UsbTarget, SimTarget>;

ConnectionTarget parse_connection_string(std::string_view text);

// Canonical text: serial://<path>?baud=N plus every setting that differs from the default, so
// parse_connection_string(to_connection_string(x)) == x.
std::string to_connection_string(const SerialSettings& settings);
std::string to_connection_string(const ConnectionTarget& target);

// The port of a usb: target among `ports`: exactly one must match the VID:PID (and the serial
// number, if given), else std::runtime_error listing what is there. Returns the target's settings
// with the path filled in.
SerialSettings resolve_usb(const UsbTarget& target, const std::vector<PortInfo>& ports);
// Same, on the ports present now (port_discovery.hpp).
SerialSettings resolve_usb(const UsbTarget& target);

// The serial settings of a serial: or usb: target (resolving the latter now); throws
// std::invalid_argument for a sim: target.
SerialSettings serial_settings(const ConnectionTarget& target);

}  // namespace imurig::rig
