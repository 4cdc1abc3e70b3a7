#include "sequences/port_url.hpp"

#include <array>
#include <charconv>
#include <stdexcept>

#include <fmt/format.h>

#include "sequences/suggest.hpp"

namespace imurig::seq {
namespace {

using namespace std::string_view_literals;

constexpr std::string_view kForms =
    "expected serial:///dev/ttyACM0?baud=115200, sim:, or usb:VID:PID (hex, e.g. usb:2341:003e)";

[[noreturn]] void bad(std::string_view text, const std::string& why) {
  throw std::invalid_argument(fmt::format("port '{}': {}", text, why));
}

std::uint16_t hex16(std::string_view text, std::string_view field, std::string_view all) {
  unsigned value = 0;
  const auto [end, ec] = std::from_chars(text.data(), text.data() + text.size(), value, 16);
  if (text.empty() || text.size() > 4 || ec != std::errc() || end != text.data() + text.size()) {
    bad(all, fmt::format("{} '{}' must be 1 to 4 hex digits", field, text));
  }
  return static_cast<std::uint16_t>(value);
}

// "key=value&key=value" with the allowed keys; calls `set` for each.
template <typename Set>
void parse_query(std::string_view query, std::string_view all,
                 std::span<const std::string_view> keys, Set set) {
  while (!query.empty()) {
    const std::size_t amp = query.find('&');
    const std::string_view item = query.substr(0, amp);
    query = amp == std::string_view::npos ? std::string_view() : query.substr(amp + 1);
    const std::size_t eq = item.find('=');
    if (eq == std::string_view::npos) bad(all, fmt::format("option '{}' needs a value", item));
    const std::string_view key = item.substr(0, eq);
    bool known = false;
    for (std::string_view k : keys) known = known || k == key;
    if (!known) {
      bad(all, fmt::format("unknown option '{}'{}", key, suggestion_suffix(key, keys)));
    }
    set(key, item.substr(eq + 1));
  }
}

}  // namespace

PortUrl parse_port_url(std::string_view text) {
  PortUrl url;
  url.text = std::string(text);
  if (text.substr(0, 4) == "sim:") {
    url.kind = PortUrl::Kind::kSim;
    url.sim_name = std::string(text.substr(4));
    for (char ch : url.sim_name) {
      const bool ok =
          (ch >= 'a' && ch <= 'z') || (ch >= '0' && ch <= '9') || ch == '-' || ch == '_';
      if (!ok) bad(text, "a simulator name uses a-z, 0-9, '-' and '_'");
    }
    return url;
  }
  if (text.substr(0, 9) == "serial://") {
    url.kind = PortUrl::Kind::kSerial;
    std::string_view rest = text.substr(9);
    const std::size_t q = rest.find('?');
    url.path = std::string(rest.substr(0, q));
    if (url.path.empty()) bad(text, "the serial port's path is missing (serial:///dev/ttyACM0)");
    if (q != std::string_view::npos) {
      static constexpr std::array kKeys{"baud"sv};
      parse_query(rest.substr(q + 1), text, kKeys, [&](std::string_view, std::string_view v) {
        std::uint32_t baud = 0;
        const auto [end, ec] = std::from_chars(v.data(), v.data() + v.size(), baud);
        if (v.empty() || ec != std::errc() || end != v.data() + v.size() || baud == 0) {
          bad(text, fmt::format("baud '{}' must be a positive integer", v));
        }
        if (baud == 1200) {
          bad(text, "1200 baud is refused: opening an Arduino Due's port at 1200 baud erases it");
        }
        url.baud = baud;
      });
    }
    return url;
  }
  if (text.substr(0, 4) == "usb:") {
    url.kind = PortUrl::Kind::kUsb;
    std::string_view rest = text.substr(4);
    const std::size_t q = rest.find('?');
    const std::string_view ids = rest.substr(0, q);
    const std::size_t colon = ids.find(':');
    if (colon == std::string_view::npos) bad(text, "expected usb:VID:PID, e.g. usb:2341:003e");
    url.vid = hex16(ids.substr(0, colon), "VID", text);
    url.pid = hex16(ids.substr(colon + 1), "PID", text);
    if (q != std::string_view::npos) {
      static constexpr std::array kKeys{"serial"sv};
      parse_query(rest.substr(q + 1), text, kKeys, [&](std::string_view, std::string_view v) {
        if (v.empty()) bad(text, "serial= needs a serial number");
        url.serial_number = std::string(v);
      });
    }
    return url;
  }
  bad(text, std::string(kForms));
}

}  // namespace imurig::seq
