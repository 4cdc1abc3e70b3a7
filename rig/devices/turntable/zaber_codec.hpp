// Zaber ASCII protocol: the one place of its grammar (docs/turntable.md,
// "The Zaber ASCII protocol"). The host driver formats commands and parses replies, info and alerts
// with it; the simulated stage parses commands and formats replies with the same code, so both ends
// speak byte for byte the same grammar.
//
//   command  /[device [axis [id]]] words [data ...][:CC]<LF>
//   reply    @nn a [id] OK|RJ BUSY|IDLE ww data[:CC]<CR><LF>
//   info     #nn a [id] text[:CC]<CR><LF>
//   alert    !nn a BUSY|IDLE ww [data][:CC]<CR><LF>
//
// Checksum :CC is the 8-bit longitudinal redundancy check of the bytes after the leading
// character up to the ':' — the two's complement of their sum — so (sum + CC) & 0xFF == 0.
// Parsing is strict (single spaces, printable ASCII, exact field shapes): a corrupted line is
// an error rather than a plausible wrong value. Nothing here throws on input; format_* throw
// std::invalid_argument for fields out of range (a programming error, not line noise).
#pragma once

#include <cstddef>
#include <cstdint>
#include <optional>
#include <span>
#include <string>
#include <string_view>
#include <variant>
#include <vector>

namespace imurig::rig::zaber {

inline constexpr std::size_t kMaxLineLength = 256;
inline constexpr int kMaxMessageId = 99;
inline constexpr int kMaxDevice = 99;
inline constexpr int kMaxAxis = 9;

// Two's complement of the low 8 bits of the byte sum of `body`.
std::uint8_t checksum(std::string_view body) noexcept;

struct Command {
  int device = 0;       // 0: every device on the chain
  int axis = 0;         // 0: the whole device
  int message_id = -1;  // -1: none; else 0..99, echoed in the reply
  std::string text;     // command words and data, "get pos", "move vel 125829"; may be empty
  bool operator==(const Command&) const = default;
};

struct Reply {
  int device = 0;
  int axis = 0;
  int message_id = -1;
  bool accepted = false;  // OK; false: RJ (data is the reason)
  bool busy = false;
  std::string warning = "--";  // highest-priority active flag, "--" if none
  std::string data;            // "0", a value, "02 FS WR", or the reject reason
  bool operator==(const Reply&) const = default;
};

struct Info {
  int device = 0;
  int axis = 0;
  int message_id = -1;
  std::string text;
  bool operator==(const Info&) const = default;
};

struct Alert {
  int device = 0;
  int axis = 0;
  bool busy = false;
  std::string warning = "--";
  std::string data;  // usually empty
  bool operator==(const Alert&) const = default;
};

using DeviceMessage = std::variant<Reply, Info, Alert>;

enum class ParseError {
  kEmpty = 1,
  kUnknownStart,     // first character is not the expected message kind
  kBadCharacter,     // a byte outside printable ASCII
  kTooLong,          // longer than kMaxLineLength
  kTruncated,        // a field is missing
  kBadField,         // a field has the wrong shape
  kBadChecksum,      // :CC present but the sum does not check
  kMissingChecksum,  // no :CC while the policy requires one
};
std::string_view to_string(ParseError error) noexcept;

enum class ChecksumPolicy { kOptional, kRequired };

template <typename T>
struct Parsed {
  std::optional<T> value;
  ParseError error = ParseError::kEmpty;
  bool checksummed = false;  // the line carried a :CC that checked

  bool ok() const noexcept { return value.has_value(); }
};

// Parses one line (terminators CR/LF, if any, are ignored at the end).
Parsed<DeviceMessage> parse_device_line(std::string_view line, ChecksumPolicy policy);
// Device side: a command line. message_id is any non-negative number the line carried (the
// device rejects ids above 99 with BADMESSAGEID); device and axis are range-checked here.
Parsed<Command> parse_command(std::string_view line, ChecksumPolicy policy);

// "/1 1 12 get pos:AC\n" (device and axis are written whenever a later field needs them).
std::string format_command(const Command& command, bool with_checksum);
// "@01 1 12 OK IDLE -- 0:CC\r\n"
std::string format_reply(const Reply& reply, bool with_checksum);
std::string format_info(const Info& info, bool with_checksum);
std::string format_alert(const Alert& alert, bool with_checksum);

// Reply data helpers.
std::optional<std::int64_t> parse_integer(std::string_view text) noexcept;
std::optional<double> parse_decimal(std::string_view text) noexcept;
// The data of a `warnings` reply, "02 FS WR" → {"FS", "WR"}; nullopt when the count and the list
// disagree or a flag is malformed.
std::optional<std::vector<std::string>> parse_warning_list(std::string_view data);
// A warning field: "--" or two upper-case letters.
bool is_warning_field(std::string_view text) noexcept;

// Splits a byte stream into lines. A line starts at one of `start_chars` and ends at CR or LF;
// bytes before a start character are line noise (counted, dropped). A start character inside a
// line ends the partial line (emitted as is: the parser rejects it unless it checks — a lost LF
// must not swallow the next message). Lines longer than max_length are dropped whole.
class LineSplitter {
 public:
  explicit LineSplitter(std::string_view start_chars, std::size_t max_length = kMaxLineLength);

  // Calls on_line(std::string_view) for each line completed by `bytes`.
  template <typename OnLine>
  void feed(std::span<const std::uint8_t> bytes, OnLine&& on_line) {
    for (const std::uint8_t b : bytes) {
      if (const auto line = push(static_cast<char>(b))) on_line(std::string_view(*line));
    }
  }

  std::uint64_t noise_bytes() const noexcept { return noise_bytes_; }
  std::uint64_t overlong_lines() const noexcept { return overlong_lines_; }
  void reset();

 private:
  // Returns a completed line, if this byte completes one. A start character that interrupts a
  // line returns the partial line and keeps the new start in the buffer.
  std::optional<std::string> push(char c);

  std::string start_chars_;
  std::size_t max_length_;
  std::string line_;
  bool in_line_ = false;
  bool overlong_ = false;
  std::uint64_t noise_bytes_ = 0;
  std::uint64_t overlong_lines_ = 0;
};

// Matches replies to outstanding requests by (device, axis, message id), in any order. A request
// to device 0 (all devices) is answered by any device. Replies that match nothing are strays.
class ReplyMatcher {
 public:
  struct Key {
    int device = 0;
    int axis = 0;
    int message_id = -1;
    bool operator==(const Key&) const = default;
  };

  void expect(const Key& key);
  bool forget(const Key& key);
  // The outstanding request this reply answers (removed), or nullopt for a stray.
  std::optional<Key> match(const Reply& reply);
  std::size_t outstanding() const noexcept { return expected_.size(); }
  void clear() noexcept { expected_.clear(); }

 private:
  std::vector<Key> expected_;
};

}  // namespace imurig::rig::zaber
