#include "rig/transport/port_discovery.hpp"

#include <libserialport.h>

#include <algorithm>
#include <cctype>
#include <memory>
#include <stdexcept>

#include <nlohmann/json.hpp>

#include "rig/transport/connection_string.hpp"

namespace imurig::rig {
namespace {

std::string text_or_empty(const char* text) {
  return text ? std::string(text) : std::string();
}

std::string last_error_message() {
  char* message = sp_last_error_message();
  std::string text = message ? message : "unknown error";
  sp_free_error_message(message);
  return text;
}

PortTransport transport_of(const sp_port* port) {
  switch (sp_get_port_transport(port)) {
    case SP_TRANSPORT_NATIVE:
      return PortTransport::kNative;
    case SP_TRANSPORT_USB:
      return PortTransport::kUsb;
    case SP_TRANSPORT_BLUETOOTH:
      return PortTransport::kBluetooth;
  }
  return PortTransport::kUnknown;
}

PortInfo describe_port(const sp_port* port) {
  PortInfo info;
  info.path = text_or_empty(sp_get_port_name(port));
  info.transport = transport_of(port);
  info.description = text_or_empty(sp_get_port_description(port));
  if (info.transport == PortTransport::kUsb) {
    int vid = 0;
    int pid = 0;
    if (sp_get_port_usb_vid_pid(port, &vid, &pid) == SP_OK) {
      info.usb_id = VidPid{static_cast<std::uint16_t>(vid), static_cast<std::uint16_t>(pid)};
    }
    int bus = 0;
    int address = 0;
    if (sp_get_port_usb_bus_address(port, &bus, &address) == SP_OK) {
      info.usb_bus = bus;
      info.usb_address = address;
    }
    info.manufacturer = text_or_empty(sp_get_port_usb_manufacturer(port));
    info.product = text_or_empty(sp_get_port_usb_product(port));
    info.serial_number = text_or_empty(sp_get_port_usb_serial(port));
  } else if (info.transport == PortTransport::kBluetooth) {
    info.bluetooth_address = text_or_empty(sp_get_port_bluetooth_address(port));
  }
  return info;
}

nlohmann::json string_or_null(const std::string& text) {
  return text.empty() ? nlohmann::json(nullptr) : nlohmann::json(text);
}

template <typename T>
nlohmann::json optional_or_null(const std::optional<T>& value) {
  return value ? nlohmann::json(*value) : nlohmann::json(nullptr);
}

}  // namespace

bool path_less(const std::string& a, const std::string& b) {
  std::size_t i = 0;
  std::size_t j = 0;
  const auto is_digit = [](char c) { return std::isdigit(static_cast<unsigned char>(c)) != 0; };
  while (i < a.size() && j < b.size()) {
    if (is_digit(a[i]) && is_digit(b[j])) {
      std::size_t i_end = i;
      std::size_t j_end = j;
      while (i_end < a.size() && is_digit(a[i_end])) ++i_end;
      while (j_end < b.size() && is_digit(b[j_end])) ++j_end;
      // Compare the digit runs as numbers without converting: strip leading zeros, then length.
      std::size_t i_first = i;
      std::size_t j_first = j;
      while (i_first + 1 < i_end && a[i_first] == '0') ++i_first;
      while (j_first + 1 < j_end && b[j_first] == '0') ++j_first;
      const std::string_view run_a(a.data() + i_first, i_end - i_first);
      const std::string_view run_b(b.data() + j_first, j_end - j_first);
      if (run_a.size() != run_b.size()) return run_a.size() < run_b.size();
      if (run_a != run_b) return run_a < run_b;
      i = i_end;
      j = j_end;
      continue;
    }
    if (a[i] != b[j]) return a[i] < b[j];
    ++i;
    ++j;
  }
  return a.size() - i < b.size() - j;
}

std::vector<PortInfo> list_ports() {
  sp_port** ports = nullptr;
  if (sp_list_ports(&ports) != SP_OK) {
    throw std::runtime_error("cannot list serial ports (libserialport): " + last_error_message());
  }
  const std::unique_ptr<sp_port*, void (*)(sp_port**)> guard(ports, sp_free_port_list);
  std::vector<PortInfo> result;
  for (sp_port** p = ports; p && *p; ++p) result.push_back(describe_port(*p));
  std::sort(result.begin(), result.end(),
            [](const PortInfo& a, const PortInfo& b) { return path_less(a.path, b.path); });
  return result;
}

std::vector<PortListing> select_ports(const std::vector<PortInfo>& ports,
                                      const PortFilter& filter) {
  std::vector<PortListing> selected;
  for (const PortInfo& port : ports) {
    if (filter.vid_pid && port.usb_id != filter.vid_pid) continue;
    PortListing listing{port, classify(port)};
    if (filter.known_only && !listing.known) continue;
    selected.push_back(std::move(listing));
  }
  return selected;
}

std::vector<PortListing> discover_ports(const PortFilter& filter) {
  return select_ports(list_ports(), filter);
}

std::string suggested_connection(const PortListing& listing) {
  SerialSettings settings;
  settings.path = listing.port.path;
  if (listing.known && listing.known->baud != 0) settings.baud = listing.known->baud;
  return to_connection_string(settings);
}

nlohmann::json to_json(const PortListing& listing) {
  const PortInfo& p = listing.port;
  nlohmann::json known = nullptr;
  if (listing.known) {
    const KnownDevice& k = *listing.known;
    known = {{"id", std::string(k.id)},
             {"name", std::string(k.name)},
             {"role", std::string(to_string(k.role))},
             {"note", std::string(k.note)},
             {"warning",
              k.warning.empty() ? nlohmann::json(nullptr) : nlohmann::json(std::string(k.warning))},
             {"assumed", k.assumed}};
  }
  return {{"path", p.path},
          {"transport", std::string(to_string(p.transport))},
          {"vid_pid", p.usb_id ? nlohmann::json(to_string(*p.usb_id)) : nlohmann::json(nullptr)},
          {"serial_number", string_or_null(p.serial_number)},
          {"manufacturer", string_or_null(p.manufacturer)},
          {"product", string_or_null(p.product)},
          {"description", string_or_null(p.description)},
          {"usb_bus", optional_or_null(p.usb_bus)},
          {"usb_address", optional_or_null(p.usb_address)},
          {"bluetooth_address", string_or_null(p.bluetooth_address)},
          {"known", known},
          {"connection", suggested_connection(listing)}};
}

nlohmann::json to_json(const std::vector<PortListing>& listings) {
  nlohmann::json array = nlohmann::json::array();
  for (const PortListing& listing : listings) array.push_back(to_json(listing));
  return array;
}

}  // namespace imurig::rig
