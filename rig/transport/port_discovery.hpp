// Serial port discovery with libserialport, which only finds ports: Asio does all I/O by path,
// because libserialport cannot open ptys and leaves VMIN = 0 on what it opens
// (docs/module-hardware.md, "The host's serial stack"). Used by `rig ports` and by `usb:VID:PID`
// connection strings.
//
// libserialport lists the ports the kernel exposes with a sysfs device (USB ACM/serial, on-board
// UARTs, Bluetooth RFCOMM); pseudo-terminals never appear here, open them by path.
#pragma once

#include <optional>
#include <string>
#include <vector>

#include <nlohmann/json_fwd.hpp>

#include "rig/transport/known_devices.hpp"

namespace imurig::rig {

// Every serial port on this machine, sorted by path (ttyACM2 before ttyACM10). Throws
// std::runtime_error with libserialport's message if enumeration fails; no ports is not an error.
std::vector<PortInfo> list_ports();

struct PortListing {
  PortInfo port;
  std::optional<KnownDevice> known;
};

struct PortFilter {
  std::optional<VidPid> vid_pid;  // only ports with this USB ID
  bool known_only = false;        // only ports classify() recognises
};

// Classifies each port and keeps those passing the filter, in the given order. Pure.
std::vector<PortListing> select_ports(const std::vector<PortInfo>& ports, const PortFilter& filter);

// list_ports() + select_ports().
std::vector<PortListing> discover_ports(const PortFilter& filter = {});

// The connection string to use for the port: serial:///dev/ttyACM0?baud=115200 with the known
// device's rate, or without a rate (the default 115200) when unknown.
std::string suggested_connection(const PortListing& listing);

// {"path", "transport", "vid_pid" (null unless USB), "serial_number", "manufacturer", "product",
//  "description", "usb_bus", "usb_address", "bluetooth_address", "known" (null or {"id", "name",
//  "role", "note", "warning", "assumed"}), "connection"}; unknown strings are null.
nlohmann::json to_json(const PortListing& listing);
nlohmann::json to_json(const std::vector<PortListing>& listings);  // a JSON array

// Natural order of device paths: digit runs compare as numbers.
bool path_less(const std::string& a, const std::string& b);

}  // namespace imurig::rig
