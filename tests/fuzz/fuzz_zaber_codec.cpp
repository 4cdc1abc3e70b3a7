// Fuzz target for the Zaber ASCII codec (rig/devices/turntable/zaber_codec.hpp): arbitrary bytes
// go through both line splitters (host side "@#!", device side "/") and every line through the
// reply/info/alert parser under both checksum policies and through the command parser. The codec
// never throws on input; a crash, a sanitizer report or a broken property is a finding:
//  - a line accepted under ChecksumPolicy::kRequired carried a checksum that checks;
//  - whatever parses, formatted again (with a checksum) and parsed again, is the same message;
//  - the data helpers (integers, decimals, warning lists, flag descriptions) never misbehave.
#include <cstddef>
#include <cstdint>
#include <cstdlib>
#include <span>
#include <string>
#include <string_view>
#include <variant>

#include "rig/devices/turntable/zaber_codec.hpp"
#include "rig/devices/turntable/zaber_errors.hpp"

namespace {

namespace zc = imurig::rig::zaber;

void require(bool condition) {
  if (!condition) std::abort();  // a finding: libFuzzer reports the input
}

template <typename T>
void round_trip(const T& message, std::string (*format)(const T&, bool)) {
  const std::string line = format(message, true);
  const auto back = zc::parse_device_line(line, zc::ChecksumPolicy::kRequired);
  // A message close to the length limit may not fit once its checksum is added: the parser
  // must then refuse it as too long, never misread it.
  if (line.size() - 2 > zc::kMaxLineLength) {
    require(!back.ok() && back.error == zc::ParseError::kTooLong);
    return;
  }
  require(back.ok() && back.checksummed);
  require(std::holds_alternative<T>(*back.value));
  require(std::get<T>(*back.value) == message);
}

void check_device_line(std::string_view line) {
  for (const auto policy : {zc::ChecksumPolicy::kOptional, zc::ChecksumPolicy::kRequired}) {
    const auto p = zc::parse_device_line(line, policy);
    if (!p.ok()) {
      require(!zc::to_string(p.error).empty());
      continue;
    }
    if (policy == zc::ChecksumPolicy::kRequired) require(p.checksummed);
    if (const auto* r = std::get_if<zc::Reply>(&*p.value)) {
      require(!r->data.empty() && zc::is_warning_field(r->warning));
      round_trip(*r, &zc::format_reply);
      (void)zc::parse_integer(r->data);
      (void)zc::parse_decimal(r->data);
      (void)zc::parse_reject_reason(r->data);
      if (const auto flags = zc::parse_warning_list(r->data)) {
        const auto described = zc::describe_flags(*flags);
        require(described.active.size() == flags->size());
        (void)described.summary();
      }
      (void)zc::run_stopping_error(r->warning);
    } else if (const auto* a = std::get_if<zc::Alert>(&*p.value)) {
      round_trip(*a, &zc::format_alert);
    } else {
      round_trip(std::get<zc::Info>(*p.value), &zc::format_info);
    }
  }
}

void check_command_line(std::string_view line) {
  const auto p = zc::parse_command(line, zc::ChecksumPolicy::kOptional);
  if (!p.ok()) return;
  const zc::Command& c = *p.value;
  // Only commands the host could have sent: ids 0..99, axis 0..9, text not starting with a
  // number (format_command refuses those).
  const std::string_view first = std::string_view(c.text).substr(0, c.text.find(' '));
  const bool numeric_first =
      !first.empty() && first.find_first_not_of("0123456789") == std::string_view::npos;
  if (c.message_id > zc::kMaxMessageId || c.axis > zc::kMaxAxis || numeric_first) return;
  for (bool cc : {false, true}) {
    const std::string formatted = zc::format_command(c, cc);
    const auto back = zc::parse_command(formatted, zc::ChecksumPolicy::kRequired);
    if (formatted.size() - 1 > zc::kMaxLineLength) {
      require(!back.ok() && back.error == zc::ParseError::kTooLong);
      continue;
    }
    require(back.ok() == cc);
    if (cc) require(*back.value == c);
  }
}

}  // namespace

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  const std::span<const std::uint8_t> bytes(data, size);
  zc::LineSplitter host_side("@#!");
  host_side.feed(bytes, [](std::string_view line) {
    require(line.size() <= zc::kMaxLineLength);
    check_device_line(line);
  });
  zc::LineSplitter device_side("/");
  device_side.feed(bytes, [](std::string_view line) { check_command_line(line); });
  // The whole input as one line too (terminators and all).
  const std::string_view whole(reinterpret_cast<const char*>(data), size);
  check_device_line(whole);
  check_command_line(whole);
  // The checksum's defining property on arbitrary bodies.
  unsigned sum = zc::checksum(whole);
  for (const char c : whole) sum += static_cast<unsigned char>(c);
  require((sum & 0xFFu) == 0u);
  return 0;
}
