// What a serial port is, from its USB identity: the rig's own devices (the Arduino Due's two ports,
// a Zaber controller) and the common USB-serial bridges (docs/transport.md, "Known devices";
// docs/module-hardware.md, "The two USB serial ports").
//
// classify() is a pure function of the port's description, so it is tested on synthetic ports;
// port_discovery.hpp fills PortInfo from libserialport.
#pragma once

#include <cstdint>
#include <optional>
#include <span>
#include <string>
#include <string_view>

namespace imurig::rig {

struct VidPid {
  std::uint16_t vid = 0;
  std::uint16_t pid = 0;
  friend bool operator==(const VidPid&, const VidPid&) = default;
};
// "2341:003e" (hexadecimal, 1–4 digits each side, either case); nullopt if malformed.
std::optional<VidPid> parse_vid_pid(std::string_view text) noexcept;
std::string to_string(VidPid id);  // "2341:003e"

enum class PortTransport { kNative, kUsb, kBluetooth, kUnknown };
std::string_view to_string(PortTransport t) noexcept;  // "native", "usb", "bluetooth", "unknown"

// One serial port as the OS describes it. Strings are empty when the OS does not know them.
struct PortInfo {
  std::string path;  // /dev/ttyACM0
  PortTransport transport = PortTransport::kUnknown;
  std::optional<VidPid> usb_id;  // USB ports only
  std::string serial_number;
  std::string manufacturer;
  std::string product;
  std::string description;  // libserialport's one-line description
  std::optional<int> usb_bus;
  std::optional<int> usb_address;
  std::string bluetooth_address;
};

enum class DeviceRole {
  kModuleLink,         // the Due's native USB port: the module's link (no reset on open)
  kModuleProgramming,  // the Due's programming port: resets the board on every open
  kBootloader,         // a Due erased into its SAM-BA bootloader
  kOtherArduino,       // another Arduino board
  kTurntable,          // a Zaber controller
  kUsbSerialBridge,    // a generic USB-serial converter: could be anything behind it
};
std::string_view to_string(DeviceRole r) noexcept;  // "module", "module-programming", ...

struct KnownDevice {
  std::string_view id;    // stable key: "arduino-due-native"
  std::string_view name;  // "Arduino Due, native USB port"
  DeviceRole role;
  std::string_view note;     // what it is for the rig
  std::string_view warning;  // a hazard of opening it; empty if none
  unsigned baud = 0;         // the rate to open it at, 0 if it depends on what is attached
  // The identification rests on an assumption rather than a documented ID (docs/transport.md).
  bool assumed = false;
};

// A VID:PID that identifies a device.
struct KnownUsbId {
  VidPid id;
  KnownDevice device;
};
// The exact-ID table, for documentation and tests. Zaber controllers behind an FTDI bridge are
// recognised by their manufacturer/product strings instead (see classify()).
std::span<const KnownUsbId> known_usb_ids() noexcept;

// What the port is, if the rig knows: exact Due/bootloader IDs first, then Zaber (by the word
// "Zaber" in the manufacturer, product or description, or Zaber's own USB vendor ID), then the
// bridge chips, then any other Arduino-vendor board. nullopt for anything else.
std::optional<KnownDevice> classify(const PortInfo& port);

}  // namespace imurig::rig
