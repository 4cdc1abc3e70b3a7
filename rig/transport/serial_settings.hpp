// Line settings of a serial port (their keys: docs/transport.md, "Connection strings").
//
// Defaults are the Zaber ASCII line (115200 8N1, no flow control: docs/turntable.md,
// "The Zaber ASCII protocol") with DTR asserted; the Arduino Due's native USB port ignores the baud
// rate but sends only while the host holds DTR or RTS (docs/module-hardware.md,
// "The two USB serial ports"), so DTR defaults to on.
//
// 1200 baud is never accepted: opening either Arduino Due port at 1200 baud and closing it (the
// "1200-baud touch") erases the board's flash, firmware included (docs/module-hardware.md,
// "The two USB serial ports").
#pragma once

#include <cstdint>
#include <span>
#include <string>
#include <string_view>

namespace imurig::rig {

enum class Parity { kNone, kOdd, kEven };
enum class StopBits { kOne, kTwo };  // 1.5 stop bits: POSIX termios cannot express it
enum class FlowControl { kNone, kSoftware, kHardware };  // XON/XOFF, RTS/CTS

// The baud rate that erases an Arduino Due.
inline constexpr unsigned kDueEraseBaud = 1200;

struct SerialSettings {
  std::string path;        // device path, e.g. /dev/ttyACM0 or a pty slave /dev/pts/3
  unsigned baud = 115200;  // one of supported_baud_rates(), never 1200
  unsigned data_bits = 8;  // 5..8
  Parity parity = Parity::kNone;
  StopBits stop_bits = StopBits::kOne;
  FlowControl flow = FlowControl::kNone;
  bool dtr = true;  // DTR line state after open (ignored by ports without modem lines)

  friend bool operator==(const SerialSettings&, const SerialSettings&) = default;
};

// The rates Boost.Asio's serial_port accepts on Linux (termios B* constants), without 0 (hang up)
// and without 1200 (erases a Due). Ascending.
std::span<const unsigned> supported_baud_rates() noexcept;

// Throws std::invalid_argument naming the port and the offending setting; for 1200 baud the
// message explains the Due erase.
void validate(const SerialSettings& settings);

// Why 1200 baud is refused, for messages.
std::string due_erase_explanation();

std::string_view to_string(Parity p) noexcept;       // "none", "odd", "even"
std::string_view to_string(StopBits s) noexcept;     // "1", "2"
std::string_view to_string(FlowControl f) noexcept;  // "none", "software", "hardware"

// Parsers for the words above (and the aliases documented in docs/transport.md); false if unknown.
bool parse_parity(std::string_view text, Parity& out) noexcept;
bool parse_stop_bits(std::string_view text, StopBits& out) noexcept;
bool parse_flow_control(std::string_view text, FlowControl& out) noexcept;

}  // namespace imurig::rig
