#include "rig/transport/serial_settings.hpp"

#include <algorithm>
#include <array>
#include <stdexcept>

namespace imurig::rig {
namespace {

// Boost.Asio 1.74 serial_port_base::baud_rate::store() on Linux accepts these and no others (it
// has no case for 1500000 or 2500000 although termios defines them). Ascending.
constexpr std::array<unsigned, 27> kBaudRates = {
    50,     75,     110,    134,     150,     200,     300,     600,     1800,
    2400,   4800,   9600,   19200,   38400,   57600,   115200,  230400,  460800,
    500000, 576000, 921600, 1000000, 1152000, 2000000, 3000000, 3500000, 4000000};
static_assert(std::is_sorted(kBaudRates.begin(), kBaudRates.end()));

std::string rate_list() {
  std::string text;
  for (const unsigned rate : kBaudRates) {
    if (!text.empty()) text += ", ";
    text += std::to_string(rate);
  }
  return text;
}

}  // namespace

std::span<const unsigned> supported_baud_rates() noexcept {
  return kBaudRates;
}

std::string due_erase_explanation() {
  return "1200 baud is refused: opening an Arduino Due port at 1200 baud and closing it (the "
         "\"1200-baud touch\") erases the board's flash, firmware included; use another rate "
         "(the Due's native USB port ignores the rate, 115200 is the default)";
}

void validate(const SerialSettings& s) {
  const std::string where = "serial port '" + s.path + "': ";
  if (s.path.empty()) throw std::invalid_argument("serial port: no device path given");
  if (s.baud == kDueEraseBaud) throw std::invalid_argument(where + due_erase_explanation());
  if (!std::binary_search(kBaudRates.begin(), kBaudRates.end(), s.baud)) {
    throw std::invalid_argument(where + "baud rate " + std::to_string(s.baud) +
                                " is not supported; use one of " + rate_list());
  }
  if (s.data_bits < 5 || s.data_bits > 8) {
    throw std::invalid_argument(where + "data bits " + std::to_string(s.data_bits) +
                                " out of range 5..8");
  }
}

std::string_view to_string(Parity p) noexcept {
  switch (p) {
    case Parity::kNone:
      return "none";
    case Parity::kOdd:
      return "odd";
    case Parity::kEven:
      return "even";
  }
  return "none";
}

std::string_view to_string(StopBits s) noexcept {
  return s == StopBits::kTwo ? "2" : "1";
}

std::string_view to_string(FlowControl f) noexcept {
  switch (f) {
    case FlowControl::kNone:
      return "none";
    case FlowControl::kSoftware:
      return "software";
    case FlowControl::kHardware:
      return "hardware";
  }
  return "none";
}

bool parse_parity(std::string_view text, Parity& out) noexcept {
  if (text == "none" || text == "n") {
    out = Parity::kNone;
  } else if (text == "odd" || text == "o") {
    out = Parity::kOdd;
  } else if (text == "even" || text == "e") {
    out = Parity::kEven;
  } else {
    return false;
  }
  return true;
}

bool parse_stop_bits(std::string_view text, StopBits& out) noexcept {
  if (text == "1") {
    out = StopBits::kOne;
  } else if (text == "2") {
    out = StopBits::kTwo;
  } else {
    return false;
  }
  return true;
}

bool parse_flow_control(std::string_view text, FlowControl& out) noexcept {
  if (text == "none") {
    out = FlowControl::kNone;
  } else if (text == "software" || text == "xonxoff") {
    out = FlowControl::kSoftware;
  } else if (text == "hardware" || text == "rtscts") {
    out = FlowControl::kHardware;
  } else {
    return false;
  }
  return true;
}

}  // namespace imurig::rig
