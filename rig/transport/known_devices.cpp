#include "rig/transport/known_devices.hpp"

#include <algorithm>
#include <array>
#include <cctype>
#include <charconv>

#include <fmt/format.h>

namespace imurig::rig {
namespace {

constexpr std::uint16_t kArduinoLlcVid = 0x2341;  // arduino.cc
constexpr std::uint16_t kArduinoSrlVid = 0x2a03;  // arduino.org: same boards, same PIDs
// Zaber Technologies' own USB vendor ID (controllers with a native USB interface). Taken from the
// public USB ID lists as we remember them, not verified on a device: an assumption.
constexpr std::uint16_t kZaberVid = 0x2939;

constexpr std::string_view kDueNativeNote =
    "IMU module link (SerialUSB): opening does not reset the board; the baud rate is ignored; "
    "it sends only while the host holds DTR or RTS";
constexpr std::string_view kDueProgrammingNote =
    "Arduino Due programming port (ATmega16U2 bridge to the SAM3X UART)";
constexpr std::string_view kDueProgrammingWarning =
    "every open resets the board (DTR edge): a running recording is lost; use the native USB "
    "port for the module";
constexpr std::string_view kBootloaderNote =
    "SAM-BA bootloader: the Due's flash was erased (1200-baud touch); reflash the firmware";
constexpr std::string_view kBridgeNote =
    "USB-serial bridge: the device behind it is unknown (a Zaber controller, another "
    "instrument, a bare adapter)";

constexpr KnownDevice kDueNative{"arduino-due-native",
                                 "Arduino Due, native USB port",
                                 DeviceRole::kModuleLink,
                                 kDueNativeNote,
                                 "",
                                 115200,
                                 false};
constexpr KnownDevice kDueProgramming{"arduino-due-programming",
                                      "Arduino Due, programming port",
                                      DeviceRole::kModuleProgramming,
                                      kDueProgrammingNote,
                                      kDueProgrammingWarning,
                                      115200,
                                      false};
constexpr KnownDevice kSamBa{"sam-ba-bootloader",
                             "Atmel SAM-BA bootloader (erased Arduino Due)",
                             DeviceRole::kBootloader,
                             kBootloaderNote,
                             "no firmware: the module will not answer",
                             0,
                             false};

constexpr KnownDevice bridge(std::string_view id, std::string_view name) {
  return {id, name, DeviceRole::kUsbSerialBridge, kBridgeNote, "", 0, false};
}

constexpr std::array<KnownUsbId, 10> kKnownIds{{
    {{kArduinoLlcVid, 0x003e}, kDueNative},
    {{kArduinoSrlVid, 0x003e}, kDueNative},
    {{kArduinoLlcVid, 0x003d}, kDueProgramming},
    {{kArduinoSrlVid, 0x003d}, kDueProgramming},
    {{0x03eb, 0x6124}, kSamBa},
    {{0x0403, 0x6001}, bridge("ftdi-ft232r", "FTDI FT232R USB-serial bridge")},
    {{0x0403, 0x6015}, bridge("ftdi-ft-x", "FTDI FT-X (FT230X/FT231X) USB-serial bridge")},
    {{0x10c4, 0xea60}, bridge("silabs-cp210x", "Silicon Labs CP210x USB-serial bridge")},
    {{0x1a86, 0x7523}, bridge("wch-ch340", "WCH CH340 USB-serial bridge")},
    {{0x067b, 0x2303}, bridge("prolific-pl2303", "Prolific PL2303 USB-serial bridge")},
}};

constexpr std::string_view kZaberNote =
    "Zaber motion controller (turntable), ASCII protocol at 115200 8N1, no flow control";
constexpr KnownDevice kZaberBridged{
    "zaber", "Zaber controller (USB-serial bridge)", DeviceRole::kTurntable, kZaberNote, "", 115200,
    true};
constexpr KnownDevice kZaberNative{
    "zaber", "Zaber controller (native USB)", DeviceRole::kTurntable, kZaberNote, "", 115200, true};
constexpr KnownDevice kOtherArduino{"arduino-other",
                                    "Arduino board (not a Due)",
                                    DeviceRole::kOtherArduino,
                                    "not the IMU module (the module is an Arduino Due)",
                                    "",
                                    0,
                                    false};

bool contains_word_zaber(std::string_view text) {
  constexpr std::string_view kWord = "zaber";
  const auto it =
      std::search(text.begin(), text.end(), kWord.begin(), kWord.end(),
                  [](char a, char b) { return std::tolower(static_cast<unsigned char>(a)) == b; });
  return it != text.end();
}

bool parse_hex16(std::string_view text, std::uint16_t& out) {
  if (text.empty() || text.size() > 4) return false;
  unsigned value = 0;
  const auto [end, ec] = std::from_chars(text.data(), text.data() + text.size(), value, 16);
  if (ec != std::errc() || end != text.data() + text.size()) return false;
  out = static_cast<std::uint16_t>(value);
  return true;
}

}  // namespace

std::optional<VidPid> parse_vid_pid(std::string_view text) noexcept {
  const std::size_t colon = text.find(':');
  if (colon == std::string_view::npos) return std::nullopt;
  VidPid id;
  if (!parse_hex16(text.substr(0, colon), id.vid)) return std::nullopt;
  if (!parse_hex16(text.substr(colon + 1), id.pid)) return std::nullopt;
  return id;
}

std::string to_string(VidPid id) {
  return fmt::format("{:04x}:{:04x}", id.vid, id.pid);
}

std::string_view to_string(PortTransport t) noexcept {
  switch (t) {
    case PortTransport::kNative:
      return "native";
    case PortTransport::kUsb:
      return "usb";
    case PortTransport::kBluetooth:
      return "bluetooth";
    case PortTransport::kUnknown:
      return "unknown";
  }
  return "unknown";
}

std::string_view to_string(DeviceRole r) noexcept {
  switch (r) {
    case DeviceRole::kModuleLink:
      return "module";
    case DeviceRole::kModuleProgramming:
      return "module-programming";
    case DeviceRole::kBootloader:
      return "bootloader";
    case DeviceRole::kOtherArduino:
      return "other-arduino";
    case DeviceRole::kTurntable:
      return "turntable";
    case DeviceRole::kUsbSerialBridge:
      return "usb-serial-bridge";
  }
  return "unknown";
}

std::span<const KnownUsbId> known_usb_ids() noexcept {
  return kKnownIds;
}

std::optional<KnownDevice> classify(const PortInfo& port) {
  const auto exact = [&]() -> const KnownUsbId* {
    if (!port.usb_id) return nullptr;
    const auto it = std::find_if(kKnownIds.begin(), kKnownIds.end(),
                                 [&](const KnownUsbId& k) { return k.id == *port.usb_id; });
    return it == kKnownIds.end() ? nullptr : &*it;
  }();
  // The Due and its bootloader are identified by ID alone: those IDs are theirs.
  if (exact && exact->device.role != DeviceRole::kUsbSerialBridge) return exact->device;
  if (port.usb_id && port.usb_id->vid == kZaberVid) return kZaberNative;
  // Zaber ships X-series controllers with an FTDI bridge that keeps FTDI's VID:PID, so only the
  // strings tell them apart. Any port whose strings name Zaber counts, whatever the bridge.
  if (contains_word_zaber(port.manufacturer) || contains_word_zaber(port.product) ||
      contains_word_zaber(port.description)) {
    return kZaberBridged;
  }
  if (exact) return exact->device;
  if (port.usb_id && (port.usb_id->vid == kArduinoLlcVid || port.usb_id->vid == kArduinoSrlVid)) {
    return kOtherArduino;
  }
  return std::nullopt;
}

}  // namespace imurig::rig
