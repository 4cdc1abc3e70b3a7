#include "rig/devices/turntable/zaber_codec.hpp"

#include <algorithm>
#include <charconv>
#include <cmath>
#include <stdexcept>

namespace imurig::rig::zaber {
namespace {

bool is_digit(char c) noexcept {
  return c >= '0' && c <= '9';
}
bool is_upper(char c) noexcept {
  return c >= 'A' && c <= 'Z';
}
bool is_printable(char c) noexcept {
  return c >= 0x20 && c <= 0x7E;
}

int hex_value(char c) noexcept {
  if (c >= '0' && c <= '9') return c - '0';
  if (c >= 'A' && c <= 'F') return c - 'A' + 10;
  if (c >= 'a' && c <= 'f') return c - 'a' + 10;
  return -1;
}

bool all_digits(std::string_view s) noexcept {
  return !s.empty() && std::all_of(s.begin(), s.end(), is_digit);
}

// A value token of reply data: numbers, words, versions ("7.28"), flags.
bool is_data_token(std::string_view s) noexcept {
  return !s.empty() && std::all_of(s.begin(), s.end(), [](char c) {
    return is_digit(c) || is_upper(c) || (c >= 'a' && c <= 'z') || c == '.' || c == '-' ||
           c == '+' || c == '_';
  });
}

std::optional<int> small_number(std::string_view s, std::size_t max_digits) noexcept {
  if (!all_digits(s) || s.size() > max_digits) return std::nullopt;
  int v = 0;
  for (char c : s) v = v * 10 + (c - '0');
  return v;
}

// Splits on single spaces; nullopt if a token is empty (double, leading or trailing space).
std::optional<std::vector<std::string_view>> split_strict(std::string_view s) {
  std::vector<std::string_view> out;
  if (s.empty()) return out;
  std::size_t start = 0;
  for (;;) {
    const std::size_t sp = s.find(' ', start);
    const std::string_view token =
        s.substr(start, sp == std::string_view::npos ? std::string_view::npos : sp - start);
    if (token.empty()) return std::nullopt;
    out.push_back(token);
    if (sp == std::string_view::npos) break;
    start = sp + 1;
  }
  return out;
}

std::string_view strip_terminators(std::string_view line) noexcept {
  while (!line.empty() && (line.back() == '\r' || line.back() == '\n')) line.remove_suffix(1);
  return line;
}

struct Framed {
  std::string_view body;  // after the leading character, before any :CC
  bool checksummed = false;
};

// Common framing checks; on success `body` excludes the start character and the checksum.
std::optional<ParseError> frame(std::string_view line, std::string_view starts,
                                ChecksumPolicy policy, Framed& out) {
  if (line.empty()) return ParseError::kEmpty;
  if (line.size() > kMaxLineLength) return ParseError::kTooLong;
  if (!std::all_of(line.begin(), line.end(), is_printable)) return ParseError::kBadCharacter;
  if (starts.find(line.front()) == std::string_view::npos) return ParseError::kUnknownStart;
  const std::size_t n = line.size();
  if (n >= 4 && line[n - 3] == ':' && hex_value(line[n - 2]) >= 0 && hex_value(line[n - 1]) >= 0) {
    const std::string_view body = line.substr(1, n - 4);
    const int cc = hex_value(line[n - 2]) * 16 + hex_value(line[n - 1]);
    if (checksum(body) != cc) return ParseError::kBadChecksum;
    out.body = body;
    out.checksummed = true;
    return std::nullopt;
  }
  if (policy == ChecksumPolicy::kRequired) return ParseError::kMissingChecksum;
  out.body = line.substr(1);
  out.checksummed = false;
  return std::nullopt;
}

std::optional<int> device_field(std::string_view s) noexcept {
  if (s.size() != 2) return std::nullopt;
  const auto v = small_number(s, 2);
  if (!v || *v < 1) return std::nullopt;
  return v;
}

std::optional<int> axis_field(std::string_view s) noexcept {
  const auto v = small_number(s, 1);
  if (!v || *v > kMaxAxis) return std::nullopt;
  return v;
}

std::optional<bool> status_field(std::string_view s) noexcept {
  if (s == "BUSY") return true;
  if (s == "IDLE") return false;
  return std::nullopt;
}

template <typename T>
Parsed<T> failure(ParseError e) {
  Parsed<T> p;
  p.error = e;
  return p;
}

Parsed<DeviceMessage> parse_reply(const std::vector<std::string_view>& t, bool checksummed) {
  using P = Parsed<DeviceMessage>;
  if (t.size() < 2) return failure<DeviceMessage>(ParseError::kTruncated);
  Reply r;
  const auto dev = device_field(t[0]);
  const auto axis = axis_field(t[1]);
  if (!dev || !axis) return failure<DeviceMessage>(ParseError::kBadField);
  r.device = *dev;
  r.axis = *axis;
  std::size_t i = 2;
  if (i < t.size() && all_digits(t[i])) {
    const auto id = small_number(t[i], 2);
    if (!id) return failure<DeviceMessage>(ParseError::kBadField);
    r.message_id = *id;
    ++i;
  }
  if (t.size() < i + 4) return failure<DeviceMessage>(ParseError::kTruncated);
  if (t[i] == "OK") {
    r.accepted = true;
  } else if (t[i] == "RJ") {
    r.accepted = false;
  } else {
    return failure<DeviceMessage>(ParseError::kBadField);
  }
  const auto busy = status_field(t[i + 1]);
  if (!busy || !is_warning_field(t[i + 2])) return failure<DeviceMessage>(ParseError::kBadField);
  r.busy = *busy;
  r.warning = std::string(t[i + 2]);
  for (std::size_t k = i + 3; k < t.size(); ++k) {
    if (!is_data_token(t[k])) return failure<DeviceMessage>(ParseError::kBadField);
    if (k > i + 3) r.data += ' ';
    r.data += t[k];
  }
  P p;
  p.value = std::move(r);
  p.checksummed = checksummed;
  return p;
}

Parsed<DeviceMessage> parse_alert(const std::vector<std::string_view>& t, bool checksummed) {
  if (t.size() < 4) return failure<DeviceMessage>(ParseError::kTruncated);
  Alert a;
  const auto dev = device_field(t[0]);
  const auto axis = axis_field(t[1]);
  const auto busy = status_field(t[2]);
  if (!dev || !axis || !busy || !is_warning_field(t[3])) {
    return failure<DeviceMessage>(ParseError::kBadField);
  }
  a.device = *dev;
  a.axis = *axis;
  a.busy = *busy;
  a.warning = std::string(t[3]);
  for (std::size_t k = 4; k < t.size(); ++k) {
    if (!is_data_token(t[k])) return failure<DeviceMessage>(ParseError::kBadField);
    if (k > 4) a.data += ' ';
    a.data += t[k];
  }
  Parsed<DeviceMessage> p;
  p.value = std::move(a);
  p.checksummed = checksummed;
  return p;
}

// Info text is free-form, so only the header is tokenised: "nn a[ id][ text]".
Parsed<DeviceMessage> parse_info(std::string_view body, bool checksummed) {
  Info info;
  const std::size_t sp1 = body.find(' ');
  if (sp1 == std::string_view::npos) return failure<DeviceMessage>(ParseError::kTruncated);
  const auto dev = device_field(body.substr(0, sp1));
  if (!dev) return failure<DeviceMessage>(ParseError::kBadField);
  std::string_view rest = body.substr(sp1 + 1);
  const std::size_t sp2 = rest.find(' ');
  const auto axis = axis_field(rest.substr(0, sp2));
  if (!axis) return failure<DeviceMessage>(ParseError::kBadField);
  info.device = *dev;
  info.axis = *axis;
  rest = sp2 == std::string_view::npos ? std::string_view{} : rest.substr(sp2 + 1);
  if (sp2 != std::string_view::npos && rest.empty()) {
    return failure<DeviceMessage>(ParseError::kBadField);  // trailing space
  }
  const std::size_t sp3 = rest.find(' ');
  const std::string_view maybe_id = rest.substr(0, sp3);
  if (all_digits(maybe_id) && maybe_id.size() <= 2) {
    info.message_id = *small_number(maybe_id, 2);
    rest = sp3 == std::string_view::npos ? std::string_view{} : rest.substr(sp3 + 1);
    if (sp3 != std::string_view::npos && rest.empty()) {
      return failure<DeviceMessage>(ParseError::kBadField);
    }
  }
  info.text = std::string(rest);
  Parsed<DeviceMessage> p;
  p.value = std::move(info);
  p.checksummed = checksummed;
  return p;
}

void append_checksum(std::string& line, bool with_checksum) {
  if (!with_checksum) return;
  static constexpr char kHex[] = "0123456789ABCDEF";
  const std::uint8_t cc = checksum(std::string_view(line).substr(1));
  line += ':';
  line += kHex[cc >> 4];
  line += kHex[cc & 0xF];
}

std::string two_digits(int v) {
  std::string s(2, '0');
  s[0] = static_cast<char>('0' + v / 10);
  s[1] = static_cast<char>('0' + v % 10);
  return s;
}

void check_device_fields(int device, int axis, std::string_view what) {
  if (device < 1 || device > kMaxDevice) {
    throw std::invalid_argument(std::string(what) + ": device " + std::to_string(device) +
                                " outside 1..99");
  }
  if (axis < 0 || axis > kMaxAxis) {
    throw std::invalid_argument(std::string(what) + ": axis " + std::to_string(axis) +
                                " outside 0..9");
  }
}

void check_text(std::string_view text, std::string_view what, bool data_tokens) {
  if (text.empty()) return;
  const auto tokens = split_strict(text);
  if (!tokens)
    throw std::invalid_argument(std::string(what) + ": bad spacing in '" + std::string(text) + "'");
  for (std::string_view t : *tokens) {
    const bool ok = data_tokens ? is_data_token(t) : std::all_of(t.begin(), t.end(), [](char c) {
      return is_printable(c) && c != ':';
    });
    if (!ok) {
      throw std::invalid_argument(std::string(what) + ": bad characters in '" + std::string(text) +
                                  "'");
    }
  }
}

}  // namespace

std::uint8_t checksum(std::string_view body) noexcept {
  unsigned sum = 0;
  for (char c : body) sum += static_cast<unsigned char>(c);
  return static_cast<std::uint8_t>((256u - (sum & 0xFFu)) & 0xFFu);
}

std::string_view to_string(ParseError error) noexcept {
  switch (error) {
    case ParseError::kEmpty:
      return "empty line";
    case ParseError::kUnknownStart:
      return "unknown message start";
    case ParseError::kBadCharacter:
      return "non-printable byte";
    case ParseError::kTooLong:
      return "line too long";
    case ParseError::kTruncated:
      return "truncated message";
    case ParseError::kBadField:
      return "malformed field";
    case ParseError::kBadChecksum:
      return "checksum mismatch";
    case ParseError::kMissingChecksum:
      return "checksum missing";
  }
  return "unknown parse error";
}

Parsed<DeviceMessage> parse_device_line(std::string_view line, ChecksumPolicy policy) {
  line = strip_terminators(line);
  Framed f;
  if (const auto e = frame(line, "@#!", policy, f)) return failure<DeviceMessage>(*e);
  if (line.front() == '#') return parse_info(f.body, f.checksummed);
  const auto tokens = split_strict(f.body);
  if (!tokens) return failure<DeviceMessage>(ParseError::kBadField);
  if (line.front() == '@') return parse_reply(*tokens, f.checksummed);
  return parse_alert(*tokens, f.checksummed);
}

Parsed<Command> parse_command(std::string_view line, ChecksumPolicy policy) {
  line = strip_terminators(line);
  Framed f;
  if (const auto e = frame(line, "/", policy, f)) return failure<Command>(*e);
  const auto tokens = split_strict(f.body);
  if (!tokens) return failure<Command>(ParseError::kBadField);
  Command c;
  std::size_t i = 0;
  // Up to three leading numbers: device, axis, message id.
  int* fields[3] = {&c.device, &c.axis, &c.message_id};
  for (; i < tokens->size() && i < 3 && all_digits((*tokens)[i]); ++i) {
    const auto v = small_number((*tokens)[i], 9);
    if (!v) return failure<Command>(ParseError::kBadField);
    *fields[i] = *v;
  }
  if (c.device > kMaxDevice || c.axis > kMaxDevice) return failure<Command>(ParseError::kBadField);
  for (std::size_t k = i; k < tokens->size(); ++k) {
    const std::string_view t = (*tokens)[k];
    if (t.find(':') != std::string_view::npos) return failure<Command>(ParseError::kBadField);
    if (k > i) c.text += ' ';
    c.text += t;
  }
  Parsed<Command> p;
  p.value = std::move(c);
  p.checksummed = f.checksummed;
  return p;
}

std::string format_command(const Command& command, bool with_checksum) {
  if (command.device < 0 || command.device > kMaxDevice) {
    throw std::invalid_argument("format_command: device " + std::to_string(command.device) +
                                " outside 0..99");
  }
  if (command.axis < 0 || command.axis > kMaxAxis) {
    throw std::invalid_argument("format_command: axis " + std::to_string(command.axis) +
                                " outside 0..9");
  }
  if (command.message_id < -1 || command.message_id > kMaxMessageId) {
    throw std::invalid_argument("format_command: message id " + std::to_string(command.message_id) +
                                " outside 0..99");
  }
  check_text(command.text, "format_command", false);
  if (!command.text.empty() && all_digits(command.text.substr(0, command.text.find(' ')))) {
    throw std::invalid_argument("format_command: text '" + command.text +
                                "' starts with a number (it would read as an address)");
  }
  std::string line = "/";
  const bool id = command.message_id >= 0;
  const bool axis = id || command.axis != 0;
  const bool device = axis || command.device != 0;
  if (device) line += std::to_string(command.device);
  if (axis) line += ' ' + std::to_string(command.axis);
  if (id) line += ' ' + std::to_string(command.message_id);
  if (!command.text.empty()) {
    if (device) line += ' ';
    line += command.text;
  }
  append_checksum(line, with_checksum);
  line += '\n';
  return line;
}

std::string format_reply(const Reply& reply, bool with_checksum) {
  check_device_fields(reply.device, reply.axis, "format_reply");
  if (reply.message_id < -1 || reply.message_id > kMaxMessageId) {
    throw std::invalid_argument("format_reply: message id outside 0..99");
  }
  if (!is_warning_field(reply.warning)) {
    throw std::invalid_argument("format_reply: warning field '" + reply.warning + "'");
  }
  if (reply.data.empty()) throw std::invalid_argument("format_reply: empty data");
  check_text(reply.data, "format_reply", true);
  std::string line = "@" + two_digits(reply.device) + ' ' + std::to_string(reply.axis);
  if (reply.message_id >= 0) line += ' ' + two_digits(reply.message_id);
  line += reply.accepted ? " OK " : " RJ ";
  line += reply.busy ? "BUSY " : "IDLE ";
  line += reply.warning + ' ' + reply.data;
  append_checksum(line, with_checksum);
  line += "\r\n";
  return line;
}

std::string format_info(const Info& info, bool with_checksum) {
  check_device_fields(info.device, info.axis, "format_info");
  if (info.message_id < -1 || info.message_id > kMaxMessageId) {
    throw std::invalid_argument("format_info: message id outside 0..99");
  }
  if (!std::all_of(info.text.begin(), info.text.end(), is_printable)) {
    throw std::invalid_argument("format_info: non-printable text");
  }
  std::string line = "#" + two_digits(info.device) + ' ' + std::to_string(info.axis);
  if (info.message_id >= 0) line += ' ' + two_digits(info.message_id);
  if (!info.text.empty()) line += ' ' + info.text;
  append_checksum(line, with_checksum);
  line += "\r\n";
  return line;
}

std::string format_alert(const Alert& alert, bool with_checksum) {
  check_device_fields(alert.device, alert.axis, "format_alert");
  if (!is_warning_field(alert.warning)) {
    throw std::invalid_argument("format_alert: warning field '" + alert.warning + "'");
  }
  check_text(alert.data, "format_alert", true);
  std::string line = "!" + two_digits(alert.device) + ' ' + std::to_string(alert.axis);
  line += alert.busy ? " BUSY " : " IDLE ";
  line += alert.warning;
  if (!alert.data.empty()) line += ' ' + alert.data;
  append_checksum(line, with_checksum);
  line += "\r\n";
  return line;
}

std::optional<std::int64_t> parse_integer(std::string_view text) noexcept {
  if (text.empty() || text.size() > 19) return std::nullopt;
  std::size_t i = (text[0] == '-' || text[0] == '+') ? 1 : 0;
  if (!all_digits(text.substr(i))) return std::nullopt;
  std::int64_t v = 0;
  const auto r = std::from_chars(text.data() + i, text.data() + text.size(), v);
  if (r.ec != std::errc() || r.ptr != text.data() + text.size()) return std::nullopt;
  return text[0] == '-' ? -v : v;
}

std::optional<double> parse_decimal(std::string_view text) noexcept {
  if (text.empty() || text.size() > 32) return std::nullopt;
  std::size_t i = (text[0] == '-' || text[0] == '+') ? 1 : 0;
  const std::string_view digits = text.substr(i);
  const std::size_t dot = digits.find('.');
  const std::string_view whole = digits.substr(0, dot);
  const std::string_view frac =
      dot == std::string_view::npos ? std::string_view{} : digits.substr(dot + 1);
  if (!all_digits(whole) || (dot != std::string_view::npos && !all_digits(frac))) {
    return std::nullopt;
  }
  double v = 0.0;
  const auto r = std::from_chars(digits.data(), digits.data() + digits.size(), v);
  if (r.ec != std::errc() || r.ptr != digits.data() + digits.size() || !std::isfinite(v)) {
    return std::nullopt;
  }
  return text[0] == '-' ? -v : v;
}

std::optional<std::vector<std::string>> parse_warning_list(std::string_view data) {
  const auto tokens = split_strict(data);
  if (!tokens || tokens->empty() || (*tokens)[0].size() != 2) return std::nullopt;
  const auto count = small_number((*tokens)[0], 2);
  if (!count || static_cast<std::size_t>(*count) != tokens->size() - 1) return std::nullopt;
  std::vector<std::string> flags;
  for (std::size_t i = 1; i < tokens->size(); ++i) {
    const std::string_view f = (*tokens)[i];
    if (f == "--" || !is_warning_field(f)) return std::nullopt;
    flags.emplace_back(f);
  }
  return flags;
}

bool is_warning_field(std::string_view text) noexcept {
  return text == "--" || (text.size() == 2 && is_upper(text[0]) && is_upper(text[1]));
}

LineSplitter::LineSplitter(std::string_view start_chars, std::size_t max_length)
    : start_chars_(start_chars), max_length_(max_length) {
  line_.reserve(max_length_ + 1);
}

void LineSplitter::reset() {
  line_.clear();
  in_line_ = false;
  overlong_ = false;
}

std::optional<std::string> LineSplitter::push(char c) {
  const bool start = start_chars_.find(c) != std::string::npos;
  if (c == '\r' || c == '\n') {
    if (!in_line_) return std::nullopt;
    in_line_ = false;
    if (overlong_) {
      overlong_ = false;
      line_.clear();
      return std::nullopt;
    }
    std::string out = std::move(line_);
    line_.clear();
    return out;
  }
  if (start) {
    std::optional<std::string> partial;
    if (in_line_ && !overlong_) partial = std::move(line_);
    line_.clear();
    line_ += c;
    in_line_ = true;
    overlong_ = false;
    return partial;
  }
  if (!in_line_) {
    ++noise_bytes_;
    return std::nullopt;
  }
  if (overlong_) return std::nullopt;
  if (line_.size() >= max_length_) {
    overlong_ = true;
    ++overlong_lines_;
    line_.clear();
    return std::nullopt;
  }
  line_ += c;
  return std::nullopt;
}

void ReplyMatcher::expect(const Key& key) {
  expected_.push_back(key);
}

bool ReplyMatcher::forget(const Key& key) {
  const auto it = std::find(expected_.begin(), expected_.end(), key);
  if (it == expected_.end()) return false;
  expected_.erase(it);
  return true;
}

std::optional<ReplyMatcher::Key> ReplyMatcher::match(const Reply& reply) {
  const auto it = std::find_if(expected_.begin(), expected_.end(), [&](const Key& k) {
    return (k.device == 0 || k.device == reply.device) && k.axis == reply.axis &&
           k.message_id == reply.message_id;
  });
  if (it == expected_.end()) return std::nullopt;
  const Key key = *it;
  expected_.erase(it);
  return key;
}

}  // namespace imurig::rig::zaber
