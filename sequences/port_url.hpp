// Connection strings for the rig's devices (docs/transport.md, "Connection strings"): which byte
// stream reaches a device.
//   serial:///dev/ttyACM0?baud=115200   a serial port or pty by path (baud defaults to 115200)
//   sim:  or  sim:NAME                  the in-process simulator
//   usb:2341:003e  [?serial=ABC123]     discover the port by USB VID:PID (hex), optionally by
//                                       serial number
#pragma once

#include <cstdint>
#include <string>
#include <string_view>

namespace imurig::seq {

struct PortUrl {
  enum class Kind { kSerial, kSim, kUsb };
  Kind kind = Kind::kSim;
  std::string text;             // as written
  std::string path;             // kSerial: device path
  std::uint32_t baud = 115200;  // kSerial
  std::string sim_name;         // kSim: "" for the default simulator
  std::uint16_t vid = 0;        // kUsb
  std::uint16_t pid = 0;        // kUsb
  std::string serial_number;    // kUsb: "" matches any
};

/// Throws std::invalid_argument with the reason; 1200 baud is refused (on an Arduino Due,
/// opening a port at 1200 baud erases the board).
PortUrl parse_port_url(std::string_view text);

}  // namespace imurig::seq
