// Port discovery: known-device classification and filters on synthetic ports (no hardware
// needed), the JSON shape, and `rig ports` on this machine through the built binary.
#include <gtest/gtest.h>

#include <sys/wait.h>
#include <unistd.h>

#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <sstream>
#include <string>

#include <nlohmann/json.hpp>

#include "rig/transport/connection_string.hpp"
#include "rig/transport/port_discovery.hpp"
#include "tests/support/rig_cli.hpp"

namespace imurig::rig {
namespace {

using ::imurig::test::RigResult;
using ::imurig::test::run_rig;
using ::imurig::test::slurp;

PortInfo usb_port(std::string path, std::uint16_t vid, std::uint16_t pid,
                  std::string manufacturer = "", std::string product = "") {
  PortInfo p;
  p.path = std::move(path);
  p.transport = PortTransport::kUsb;
  p.usb_id = VidPid{vid, pid};
  p.manufacturer = std::move(manufacturer);
  p.product = std::move(product);
  p.description = p.product;
  return p;
}

std::string id_of(const PortInfo& p) {
  const auto known = classify(p);
  return known ? std::string(known->id) : "";
}

TEST(KnownDevices, ArduinoDueNativeAndProgrammingPortsFromBothVendors) {
  for (const std::uint16_t vid : {std::uint16_t{0x2341}, std::uint16_t{0x2a03}}) {
    const auto native = classify(usb_port("/dev/ttyACM0", vid, 0x003e));
    ASSERT_TRUE(native);
    EXPECT_EQ(native->role, DeviceRole::kModuleLink);
    EXPECT_TRUE(native->warning.empty());
    EXPECT_FALSE(native->assumed);
    const auto programming = classify(usb_port("/dev/ttyACM1", vid, 0x003d));
    ASSERT_TRUE(programming);
    EXPECT_EQ(programming->role, DeviceRole::kModuleProgramming);
    EXPECT_NE(programming->warning.find("resets the board"), std::string_view::npos);
  }
  EXPECT_EQ(id_of(usb_port("/dev/ttyACM0", 0x03eb, 0x6124)), "sam-ba-bootloader");
  EXPECT_EQ(id_of(usb_port("/dev/ttyACM0", 0x2341, 0x0043, "Arduino", "Uno")), "arduino-other");
}

TEST(KnownDevices, CommonBridgesByVidPid) {
  EXPECT_EQ(id_of(usb_port("/dev/ttyUSB0", 0x0403, 0x6001, "FTDI", "FT232R USB UART")),
            "ftdi-ft232r");
  EXPECT_EQ(id_of(usb_port("/dev/ttyUSB0", 0x0403, 0x6015)), "ftdi-ft-x");
  EXPECT_EQ(id_of(usb_port("/dev/ttyUSB0", 0x10c4, 0xea60)), "silabs-cp210x");
  EXPECT_EQ(id_of(usb_port("/dev/ttyUSB0", 0x1a86, 0x7523)), "wch-ch340");
  EXPECT_EQ(id_of(usb_port("/dev/ttyUSB0", 0x067b, 0x2303)), "prolific-pl2303");
  const auto bridge = classify(usb_port("/dev/ttyUSB0", 0x10c4, 0xea60));
  ASSERT_TRUE(bridge);
  EXPECT_EQ(bridge->role, DeviceRole::kUsbSerialBridge);
  EXPECT_EQ(bridge->baud, 0u);  // depends on what is behind it
}

TEST(KnownDevices, ZaberByItsStringsBehindAnFtdiBridgeOrByItsVendorId) {
  const auto zaber =
      classify(usb_port("/dev/ttyUSB0", 0x0403, 0x6001, "Zaber Technologies Inc.", "X-MCB1"));
  ASSERT_TRUE(zaber);
  EXPECT_EQ(zaber->id, "zaber");
  EXPECT_EQ(zaber->role, DeviceRole::kTurntable);
  EXPECT_EQ(zaber->baud, 115200u);
  EXPECT_TRUE(zaber->assumed);
  EXPECT_EQ(id_of(usb_port("/dev/ttyUSB0", 0x0403, 0x6015, "FTDI", "ZABER X-MCC4")), "zaber");
  EXPECT_EQ(id_of(usb_port("/dev/ttyACM0", 0x2939, 0x0001)), "zaber");
  // The Due's IDs are never overridden by strings.
  EXPECT_EQ(id_of(usb_port("/dev/ttyACM0", 0x2341, 0x003e, "zaber", "zaber")),
            "arduino-due-native");
}

TEST(KnownDevices, UnknownPortsAreNotClassified) {
  EXPECT_FALSE(classify(usb_port("/dev/ttyACM0", 0x1234, 0x5678, "Acme", "Widget")));
  PortInfo native;
  native.path = "/dev/ttyS0";
  native.transport = PortTransport::kNative;
  EXPECT_FALSE(classify(native));
}

TEST(KnownDevices, TableHoldsEveryDocumentedId) {
  int due_ports = 0;
  for (const KnownUsbId& k : known_usb_ids()) {
    if (k.device.role == DeviceRole::kModuleLink || k.device.role == DeviceRole::kModuleProgramming)
      ++due_ports;
  }
  EXPECT_EQ(due_ports, 4);  // 003e and 003d under 2341 and 2a03
}

TEST(VidPidText, ParsesHexInEitherCaseAndFormatsLowercase) {
  EXPECT_EQ(parse_vid_pid("2341:003E"), (VidPid{0x2341, 0x003e}));
  EXPECT_EQ(parse_vid_pid("403:6001"), (VidPid{0x0403, 0x6001}));
  EXPECT_EQ(to_string(VidPid{0x0403, 0x6001}), "0403:6001");
  for (const char* bad : {"", "2341", "2341:", ":003e", "2341:003e:1", "12345:1", "g341:003e",
                          "2341:-3e", " 2341:003e"}) {
    EXPECT_FALSE(parse_vid_pid(bad)) << bad;
  }
}

TEST(PortDiscovery, FiltersByVidPidAndKnownness) {
  PortInfo plain;
  plain.path = "/dev/ttyS0";
  plain.transport = PortTransport::kNative;
  const std::vector<PortInfo> ports = {usb_port("/dev/ttyACM0", 0x2341, 0x003e), plain,
                                       usb_port("/dev/ttyUSB0", 0x1234, 0x5678)};
  EXPECT_EQ(select_ports(ports, {}).size(), 3u);
  const auto known = select_ports(ports, {std::nullopt, true});
  ASSERT_EQ(known.size(), 1u);
  EXPECT_EQ(known[0].port.path, "/dev/ttyACM0");
  const auto by_id = select_ports(ports, {VidPid{0x1234, 0x5678}, false});
  ASSERT_EQ(by_id.size(), 1u);
  EXPECT_EQ(by_id[0].port.path, "/dev/ttyUSB0");
  EXPECT_FALSE(by_id[0].known);
  EXPECT_TRUE(select_ports(ports, {VidPid{0x1234, 0x5678}, true}).empty());
}

TEST(PortDiscovery, JsonCarriesIdentityKnownDeviceAndConnection) {
  PortInfo due = usb_port("/dev/ttyACM1", 0x2341, 0x003d, "Arduino (www.arduino.cc)",
                          "Arduino Due Prog. Port");
  due.serial_number = "7543";
  due.usb_bus = 1;
  due.usb_address = 7;
  const auto listings = select_ports({due}, {});
  const nlohmann::json j = to_json(listings);
  ASSERT_TRUE(j.is_array());
  ASSERT_EQ(j.size(), 1u);
  const auto& p = j[0];
  EXPECT_EQ(p["path"], "/dev/ttyACM1");
  EXPECT_EQ(p["transport"], "usb");
  EXPECT_EQ(p["vid_pid"], "2341:003d");
  EXPECT_EQ(p["serial_number"], "7543");
  EXPECT_EQ(p["product"], "Arduino Due Prog. Port");
  EXPECT_EQ(p["usb_bus"], 1);
  EXPECT_TRUE(p["bluetooth_address"].is_null());
  EXPECT_EQ(p["known"]["id"], "arduino-due-programming");
  EXPECT_EQ(p["known"]["role"], "module-programming");
  EXPECT_TRUE(p["known"]["warning"].is_string());
  EXPECT_EQ(p["connection"], "serial:///dev/ttyACM1?baud=115200");
  // The suggested connection string parses back to the port.
  EXPECT_EQ(serial_settings(parse_connection_string(p["connection"].get<std::string>())).path,
            "/dev/ttyACM1");
  PortInfo plain;
  plain.path = "/dev/ttyS4";
  plain.transport = PortTransport::kNative;
  const nlohmann::json q = to_json(select_ports({plain}, {}))[0];
  EXPECT_TRUE(q["vid_pid"].is_null());
  EXPECT_TRUE(q["known"].is_null());
  EXPECT_TRUE(q["serial_number"].is_null());
}

TEST(PortDiscovery, PathsSortNaturally) {
  EXPECT_TRUE(path_less("/dev/ttyACM2", "/dev/ttyACM10"));
  EXPECT_FALSE(path_less("/dev/ttyACM10", "/dev/ttyACM2"));
  EXPECT_TRUE(path_less("/dev/ttyACM9", "/dev/ttyUSB0"));
  EXPECT_TRUE(path_less("/dev/ttyS1", "/dev/ttyS01x"));
  EXPECT_FALSE(path_less("/dev/ttyS1", "/dev/ttyS1"));
}

TEST(PortDiscovery, ListingThisMachineSucceeds) {
  const std::vector<PortInfo> ports = list_ports();
  for (std::size_t i = 1; i < ports.size(); ++i) {
    EXPECT_FALSE(path_less(ports[i].path, ports[i - 1].path));
  }
  for (const PortInfo& p : ports) EXPECT_FALSE(p.path.empty());
}

TEST(RigPorts, JsonListsWhatDiscoveryFinds) {
  const RigResult r = run_rig("ports --format json");
  ASSERT_EQ(r.exit_code, 0) << r.out;
  const nlohmann::json j = nlohmann::json::parse(r.out);
  ASSERT_TRUE(j.is_array());
  EXPECT_EQ(j.size(), list_ports().size());
  for (const auto& port : j) {
    EXPECT_TRUE(port.contains("path"));
    EXPECT_TRUE(port.contains("known"));
  }
  const RigResult filtered = run_rig("ports --format json --known --vid-pid 2341:003e");
  ASSERT_EQ(filtered.exit_code, 0) << filtered.out;
  const nlohmann::json f = nlohmann::json::parse(filtered.out);
  for (const auto& port : f) EXPECT_EQ(port["vid_pid"], "2341:003e");
}

TEST(RigPorts, TextSaysWhenThereAreNoPorts) {
  const std::vector<PortInfo> ports = list_ports();
  const RigResult r = run_rig("ports");
  ASSERT_EQ(r.exit_code, 0) << r.out;
  if (ports.empty()) {
    EXPECT_NE(r.out.find("no serial ports found"), std::string::npos) << r.out;
  } else {
    EXPECT_NE(r.out.find("PATH"), std::string::npos) << r.out;
    EXPECT_NE(r.out.find(ports.front().path), std::string::npos) << r.out;
  }
  // An ID no device has (0000:0000 is not assigned): nothing matches, still exit 0.
  const RigResult none = run_rig("ports --vid-pid 0000:0000");
  ASSERT_EQ(none.exit_code, 0) << none.out;
  EXPECT_NE(none.out.find(ports.empty() ? "no serial ports found" : "no serial ports match"),
            std::string::npos)
      << none.out;
  // The old flag still works, with a notice naming its replacement.
  const RigResult json = run_rig("ports --json --vid-pid 0000:0000");
  ASSERT_EQ(json.exit_code, 0) << json.out;
  EXPECT_EQ(nlohmann::json::parse(json.out), nlohmann::json::array());
  EXPECT_NE(json.err.find("--json is deprecated: use --format json"), std::string::npos)
      << json.err;
  const RigResult lines = run_rig("ports --format jsonl --vid-pid 0000:0000");
  ASSERT_EQ(lines.exit_code, 0) << lines.output;
  EXPECT_EQ(lines.out, "");  // no records, no lines
}

TEST(RigPorts, BadVidPidNamesTheOption) {
  const RigResult r = run_rig("ports --vid-pid arduino");
  EXPECT_NE(r.exit_code, 0);
  EXPECT_NE(r.err.find("--vid-pid 'arduino'"), std::string::npos) << r.output;
}

}  // namespace
}  // namespace imurig::rig
