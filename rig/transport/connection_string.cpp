#include "rig/transport/connection_string.hpp"

#include <algorithm>
#include <charconv>
#include <stdexcept>

#include "rig/transport/port_discovery.hpp"

namespace imurig::rig {
namespace {

constexpr std::string_view kSerialKeys = "baud, data, parity, stop, flow, dtr";

class Parser {
 public:
  explicit Parser(std::string_view text) : text_(text) {}

  [[noreturn]] void fail(const std::string& why) const {
    throw std::invalid_argument("connection string '" + std::string(text_) + "': " + why);
  }
  [[noreturn]] void bad_value(std::string_view key, std::string_view value,
                              const std::string& expected) const {
    fail("bad value '" + std::string(value) + "' for key '" + std::string(key) + "': " + expected);
  }

  // %XX escapes (RFC 3986) in paths, names and values.
  std::string decode(std::string_view part) const {
    std::string out;
    out.reserve(part.size());
    for (std::size_t i = 0; i < part.size(); ++i) {
      if (part[i] != '%') {
        out += part[i];
        continue;
      }
      unsigned value = 0;
      const char* first = part.data() + i + 1;
      if (i + 2 >= part.size() || std::from_chars(first, first + 2, value, 16).ptr != first + 2) {
        fail("bad percent escape at offset " + std::to_string(i));
      }
      out += static_cast<char>(value);
      i += 2;
    }
    return out;
  }

  std::vector<std::pair<std::string, std::string>> query(std::string_view q) const {
    std::vector<std::pair<std::string, std::string>> items;
    if (q.empty()) return items;
    std::size_t start = 0;
    for (;;) {
      const std::size_t end = std::min(q.find('&', start), q.size());
      const std::string_view item = q.substr(start, end - start);
      const std::size_t eq = item.find('=');
      if (eq == std::string_view::npos || eq == 0) {
        fail("query item '" + std::string(item) + "' is not key=value");
      }
      std::string key = decode(item.substr(0, eq));
      if (std::any_of(items.begin(), items.end(),
                      [&](const auto& kv) { return kv.first == key; })) {
        fail("key '" + key + "' given twice");
      }
      items.emplace_back(std::move(key), decode(item.substr(eq + 1)));
      if (end == q.size()) break;
      start = end + 1;
    }
    return items;
  }

  void apply_serial_key(SerialSettings& s, const std::string& key, const std::string& value) const {
    if (key == "baud") {
      unsigned baud = 0;
      const auto [end, ec] = std::from_chars(value.data(), value.data() + value.size(), baud);
      if (ec != std::errc() || end != value.data() + value.size()) {
        bad_value(key, value, "expected a whole number of bits per second");
      }
      if (baud == kDueEraseBaud) bad_value(key, value, due_erase_explanation());
      const auto rates = supported_baud_rates();
      if (!std::binary_search(rates.begin(), rates.end(), baud)) {
        std::string list;
        for (const unsigned r : rates) list += (list.empty() ? "" : ", ") + std::to_string(r);
        bad_value(key, value, "not a supported rate; use one of " + list);
      }
      s.baud = baud;
    } else if (key == "data") {
      if (value.size() != 1 || value[0] < '5' || value[0] > '8') {
        bad_value(key, value, "expected 5, 6, 7 or 8 data bits");
      }
      s.data_bits = static_cast<unsigned>(value[0] - '0');
    } else if (key == "parity") {
      if (!parse_parity(value, s.parity)) bad_value(key, value, "expected none, odd or even");
    } else if (key == "stop") {
      if (!parse_stop_bits(value, s.stop_bits)) bad_value(key, value, "expected 1 or 2");
    } else if (key == "flow") {
      if (!parse_flow_control(value, s.flow)) {
        bad_value(key, value, "expected none, hardware (rtscts) or software (xonxoff)");
      }
    } else if (key == "dtr") {
      if (value == "1" || value == "on" || value == "true") {
        s.dtr = true;
      } else if (value == "0" || value == "off" || value == "false") {
        s.dtr = false;
      } else {
        bad_value(key, value, "expected 1 or 0");
      }
    } else {
      fail("unknown key '" + key + "' (serial keys: " + std::string(kSerialKeys) + ")");
    }
  }

  SerialTarget serial(std::string_view rest) const {
    const std::size_t q = rest.find('?');
    SerialTarget target;
    target.settings.path = decode(rest.substr(0, q));
    if (target.settings.path.empty() || target.settings.path.front() != '/') {
      fail("expected an absolute device path, e.g. serial:///dev/ttyACM0");
    }
    if (q != std::string_view::npos) {
      for (const auto& [key, value] : query(rest.substr(q + 1))) {
        apply_serial_key(target.settings, key, value);
      }
    }
    return target;
  }

  UsbTarget usb(std::string_view rest) const {
    const std::size_t q = rest.find('?');
    const std::string_view id_text = rest.substr(0, q);
    const auto id = parse_vid_pid(id_text);
    if (!id) fail("expected usb:VID:PID with hexadecimal IDs, e.g. usb:2341:003e");
    UsbTarget target;
    target.id = *id;
    target.settings.path.clear();
    if (q != std::string_view::npos) {
      for (const auto& [key, value] : query(rest.substr(q + 1))) {
        if (key == "serial") {
          if (value.empty()) bad_value(key, value, "expected a USB serial number");
          target.serial_number = value;
        } else if (key == "baud" || key == "data" || key == "parity" || key == "stop" ||
                   key == "flow" || key == "dtr") {
          apply_serial_key(target.settings, key, value);
        } else {
          fail("unknown key '" + key + "' (usb keys: serial, " + std::string(kSerialKeys) + ")");
        }
      }
    }
    return target;
  }

  SimTarget sim(std::string_view rest) const {
    const std::size_t q = rest.find('?');
    SimTarget target;
    target.name = decode(rest.substr(0, q));
    if (q != std::string_view::npos) target.options = query(rest.substr(q + 1));
    return target;
  }

 private:
  std::string_view text_;
};

bool starts_with(std::string_view text, std::string_view prefix) {
  return text.substr(0, prefix.size()) == prefix;
}

std::string encode(std::string_view text) {
  static constexpr char kHex[] = "0123456789ABCDEF";
  std::string out;
  for (const char c : text) {
    const auto u = static_cast<unsigned char>(c);
    if (u <= 0x20 || u >= 0x7f || c == '%' || c == '?' || c == '&' || c == '=' || c == '#') {
      out += '%';
      out += kHex[u >> 4];
      out += kHex[u & 0xF];
    } else {
      out += c;
    }
  }
  return out;
}

// "&key=value" for every setting that differs from the default (baud is always written).
std::string settings_query(const SerialSettings& s) {
  const SerialSettings d;
  std::string q = "baud=" + std::to_string(s.baud);
  if (s.data_bits != d.data_bits) q += "&data=" + std::to_string(s.data_bits);
  if (s.parity != d.parity) q += "&parity=" + std::string(to_string(s.parity));
  if (s.stop_bits != d.stop_bits) q += "&stop=" + std::string(to_string(s.stop_bits));
  if (s.flow != d.flow) q += "&flow=" + std::string(to_string(s.flow));
  if (s.dtr != d.dtr) q += std::string("&dtr=") + (s.dtr ? "1" : "0");
  return q;
}

std::string describe_ports(const std::vector<PortInfo>& ports) {
  if (ports.empty()) return "no serial ports present";
  std::string text = "ports present:";
  for (const PortInfo& p : ports) {
    text += " " + p.path + " (" + (p.usb_id ? to_string(*p.usb_id) : "no USB ID");
    if (!p.serial_number.empty()) text += ", serial " + p.serial_number;
    text += ")";
  }
  return text;
}

}  // namespace

std::optional<std::string> SimTarget::option(std::string_view key) const {
  for (const auto& [k, v] : options) {
    if (k == key) return v;
  }
  return std::nullopt;
}

ConnectionTarget parse_connection_string(std::string_view text) {
  const Parser parser(text);
  if (starts_with(text, "serial://")) return parser.serial(text.substr(9));
  if (starts_with(text, "serial:")) return parser.serial(text.substr(7));
  if (starts_with(text, "/")) return parser.serial(text);
  if (starts_with(text, "usb:")) return parser.usb(text.substr(4));
  if (starts_with(text, "sim:")) return parser.sim(text.substr(4));
  parser.fail(
      "unknown kind; expected serial:///dev/..., a device path /dev/..., usb:VID:PID or sim:NAME");
}

std::string to_connection_string(const SerialSettings& settings) {
  return "serial://" + encode(settings.path) + "?" + settings_query(settings);
}

std::string to_connection_string(const ConnectionTarget& target) {
  if (const auto* serial = std::get_if<SerialTarget>(&target)) {
    return to_connection_string(serial->settings);
  }
  if (const auto* usb = std::get_if<UsbTarget>(&target)) {
    std::string text = "usb:" + to_string(usb->id) + "?";
    if (!usb->serial_number.empty()) text += "serial=" + encode(usb->serial_number) + "&";
    return text + settings_query(usb->settings);
  }
  const auto& sim = std::get<SimTarget>(target);
  std::string text = "sim:" + encode(sim.name);
  char separator = '?';
  for (const auto& [key, value] : sim.options) {
    text += separator + encode(key) + "=" + encode(value);
    separator = '&';
  }
  return text;
}

SerialSettings resolve_usb(const UsbTarget& target, const std::vector<PortInfo>& ports) {
  std::vector<const PortInfo*> matches;
  for (const PortInfo& p : ports) {
    if (p.usb_id != target.id) continue;
    if (!target.serial_number.empty() && p.serial_number != target.serial_number) continue;
    matches.push_back(&p);
  }
  const std::string what =
      "connection string '" + to_connection_string(ConnectionTarget(target)) + "': ";
  if (matches.empty()) {
    std::string wanted = "USB ID " + to_string(target.id);
    if (!target.serial_number.empty()) wanted += " and serial number " + target.serial_number;
    throw std::runtime_error(what + "no serial port with " + wanted + "; " + describe_ports(ports));
  }
  if (matches.size() > 1) {
    std::string list;
    for (const PortInfo* p : matches) {
      list += (list.empty() ? "" : ", ") + p->path + " (serial " +
              (p->serial_number.empty() ? std::string("unknown") : p->serial_number) + ")";
    }
    throw std::runtime_error(what + "several ports match: " + list +
                             "; add ?serial=... to choose one");
  }
  SerialSettings settings = target.settings;
  settings.path = matches.front()->path;
  return settings;
}

SerialSettings resolve_usb(const UsbTarget& target) {
  return resolve_usb(target, list_ports());
}

SerialSettings serial_settings(const ConnectionTarget& target) {
  if (const auto* serial = std::get_if<SerialTarget>(&target)) return serial->settings;
  if (const auto* usb = std::get_if<UsbTarget>(&target)) return resolve_usb(*usb);
  throw std::invalid_argument("connection string '" + to_connection_string(target) +
                              "' names an in-process simulator, not a serial port");
}

}  // namespace imurig::rig
