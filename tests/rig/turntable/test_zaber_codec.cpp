// The Zaber ASCII codec: every message kind, the protocol's worked checksums (docs/turntable.md,
// "Grammar subset"), malformed and truncated lines, unknown flags, replies out of order and alerts
// between replies.
#include <gtest/gtest.h>

#include <string>
#include <vector>

#include "rig/devices/turntable/zaber_codec.hpp"
#include "rig/devices/turntable/zaber_errors.hpp"

namespace imurig::rig::zaber {
namespace {

std::span<const std::uint8_t> bytes(const std::string& s) {
  return {reinterpret_cast<const std::uint8_t*>(s.data()), s.size()};
}

Reply reply_of(std::string_view line, ChecksumPolicy policy = ChecksumPolicy::kOptional) {
  const auto p = parse_device_line(line, policy);
  EXPECT_TRUE(p.ok()) << line << ": " << to_string(p.error);
  if (!p.ok()) return {};
  EXPECT_TRUE(std::holds_alternative<Reply>(*p.value)) << line;
  return std::get<Reply>(*p.value);
}

ParseError error_of(std::string_view line, ChecksumPolicy policy = ChecksumPolicy::kOptional) {
  const auto p = parse_device_line(line, policy);
  EXPECT_FALSE(p.ok()) << line;
  return p.error;
}

TEST(ZaberChecksum, MatchesTheReferenceWorkedValues) {
  EXPECT_EQ(checksum("1 1 get pos"), 0xAC);
  EXPECT_EQ(checksum("1 1 move vel 125829"), 0xE5);
  EXPECT_EQ(checksum("01 1 OK BUSY -- 0"), 0x67);
  EXPECT_EQ(format_command({1, 1, -1, "get pos"}, true), "/1 1 get pos:AC\n");
  EXPECT_EQ(format_command({1, 1, -1, "move vel 125829"}, true), "/1 1 move vel 125829:E5\n");
  Reply r;
  r.device = 1;
  r.axis = 1;
  r.accepted = true;
  r.busy = true;
  r.data = "0";
  EXPECT_EQ(format_reply(r, true), "@01 1 OK BUSY -- 0:67\r\n");
  // (sum + CC) & 0xFF == 0 for every body.
  for (std::string body : {"", "x", "01 1 12 OK IDLE FS 1536000", "1 warnings clear"}) {
    unsigned sum = checksum(body);
    for (char c : body) sum += static_cast<unsigned char>(c);
    EXPECT_EQ(sum & 0xFFu, 0u) << body;
  }
}

TEST(ZaberCodec, FormatsCommandsWithAddressAndMessageId) {
  EXPECT_EQ(format_command({0, 0, -1, ""}, false), "/\n");
  EXPECT_EQ(format_command({0, 0, -1, "get pos"}, false), "/get pos\n");
  EXPECT_EQ(format_command({1, 0, -1, "warnings"}, false), "/1 warnings\n");
  EXPECT_EQ(format_command({1, 1, -1, ""}, false), "/1 1\n");
  EXPECT_EQ(format_command({1, 1, 7, "move rel -1536000"}, false), "/1 1 7 move rel -1536000\n");
  EXPECT_EQ(format_command({2, 0, 0, "get deviceid"}, false), "/2 0 0 get deviceid\n");
  EXPECT_THROW(format_command({1, 1, 100, "get pos"}, false), std::invalid_argument);
  EXPECT_THROW(format_command({100, 1, -1, "get pos"}, false), std::invalid_argument);
  EXPECT_THROW(format_command({1, 1, -1, "get pos\n/1 estop"}, false), std::invalid_argument);
  EXPECT_THROW(format_command({1, 1, -1, "12 get"}, false), std::invalid_argument);
}

TEST(ZaberCodec, ParsesCommandsOnTheDeviceSide) {
  auto c = parse_command("/1 1 12 move vel 125829:E5", ChecksumPolicy::kOptional);
  EXPECT_FALSE(c.ok());  // the checksum covers the id too: :E5 is for "1 1 move vel 125829"
  EXPECT_EQ(c.error, ParseError::kBadChecksum);
  c = parse_command("/1 1 move vel 125829:E5\n", ChecksumPolicy::kRequired);
  ASSERT_TRUE(c.ok());
  EXPECT_TRUE(c.checksummed);
  EXPECT_EQ(*c.value, (Command{1, 1, -1, "move vel 125829"}));
  c = parse_command("/", ChecksumPolicy::kOptional);
  ASSERT_TRUE(c.ok());
  EXPECT_EQ(*c.value, (Command{0, 0, -1, ""}));
  c = parse_command("/2 get system.voltage\r\n", ChecksumPolicy::kOptional);
  ASSERT_TRUE(c.ok());
  EXPECT_EQ(*c.value, (Command{2, 0, -1, "get system.voltage"}));
  c = parse_command("/1 1 123 get pos", ChecksumPolicy::kOptional);
  ASSERT_TRUE(c.ok());  // the device answers an id above 99 with BADMESSAGEID
  EXPECT_EQ(c.value->message_id, 123);
  EXPECT_EQ(parse_command("/1 1 get pos", ChecksumPolicy::kRequired).error,
            ParseError::kMissingChecksum);
  EXPECT_EQ(parse_command("@01 1 OK IDLE -- 0", ChecksumPolicy::kOptional).error,
            ParseError::kUnknownStart);
  EXPECT_EQ(parse_command("/1  1 get pos", ChecksumPolicy::kOptional).error, ParseError::kBadField);
  EXPECT_EQ(parse_command("/100 get pos", ChecksumPolicy::kOptional).error, ParseError::kBadField);
  EXPECT_EQ(parse_command("/1 1 get pos:A", ChecksumPolicy::kOptional).error,
            ParseError::kBadField);
  // Round trip through the formatter, with and without checksum.
  for (const Command& cmd : {Command{1, 1, 42, "get pos"}, Command{3, 0, -1, "warnings clear"},
                             Command{0, 0, -1, ""}, Command{1, 1, 0, "move rel 13"}}) {
    for (bool cc : {false, true}) {
      const auto back = parse_command(format_command(cmd, cc), ChecksumPolicy::kOptional);
      ASSERT_TRUE(back.ok());
      EXPECT_EQ(*back.value, cmd);
      EXPECT_EQ(back.checksummed, cc);
    }
  }
}

TEST(ZaberCodec, ParsesRepliesOfEveryShape) {
  Reply r = reply_of("@01 1 OK BUSY -- 0:67\r\n", ChecksumPolicy::kRequired);
  EXPECT_EQ(r.device, 1);
  EXPECT_EQ(r.axis, 1);
  EXPECT_EQ(r.message_id, -1);
  EXPECT_TRUE(r.accepted);
  EXPECT_TRUE(r.busy);
  EXPECT_EQ(r.warning, "--");
  EXPECT_EQ(r.data, "0");

  r = reply_of("@01 1 12 OK IDLE -- 1536000");
  EXPECT_EQ(r.message_id, 12);
  EXPECT_FALSE(r.busy);
  EXPECT_EQ(r.data, "1536000");

  r = reply_of("@01 0 OK IDLE WR 01 WR");  // a `warnings` reply (docs/turntable.md)
  EXPECT_EQ(r.axis, 0);
  EXPECT_EQ(r.warning, "WR");
  EXPECT_EQ(r.data, "01 WR");
  EXPECT_EQ(parse_warning_list(r.data), (std::vector<std::string>{"WR"}));

  r = reply_of("@07 1 3 RJ IDLE -- BADDATA");
  EXPECT_FALSE(r.accepted);
  EXPECT_EQ(r.message_id, 3);
  EXPECT_EQ(parse_reject_reason(r.data), RejectReason::kBadData);

  r = reply_of("@01 1 OK IDLE -- -42");
  EXPECT_EQ(parse_integer(r.data), -42);
  r = reply_of("@01 0 OK IDLE -- 24.1");
  EXPECT_DOUBLE_EQ(*parse_decimal(r.data), 24.1);

  // Formatting round-trips.
  Reply s;
  s.device = 12;
  s.axis = 1;
  s.message_id = 5;
  s.accepted = false;
  s.warning = "FS";
  s.data = "STATUSBUSY";
  for (bool cc : {false, true}) {
    const auto back = parse_device_line(format_reply(s, cc), ChecksumPolicy::kOptional);
    ASSERT_TRUE(back.ok());
    EXPECT_EQ(std::get<Reply>(*back.value), s);
  }
}

TEST(ZaberCodec, ParsesInfoAndAlerts) {
  auto p = parse_device_line("#01 0 Zaber rotary stage", ChecksumPolicy::kOptional);
  ASSERT_TRUE(p.ok());
  const Info info = std::get<Info>(*p.value);
  EXPECT_EQ(info.device, 1);
  EXPECT_EQ(info.axis, 0);
  EXPECT_EQ(info.message_id, -1);
  EXPECT_EQ(info.text, "Zaber rotary stage");
  p = parse_device_line("#01 1 44 line  with  spaces", ChecksumPolicy::kOptional);
  ASSERT_TRUE(p.ok());
  EXPECT_EQ(std::get<Info>(*p.value).message_id, 44);
  EXPECT_EQ(std::get<Info>(*p.value).text, "line  with  spaces");
  p = parse_device_line("#01 1", ChecksumPolicy::kOptional);
  ASSERT_TRUE(p.ok());
  EXPECT_EQ(std::get<Info>(*p.value).text, "");

  p = parse_device_line("!01 1 IDLE --", ChecksumPolicy::kOptional);
  ASSERT_TRUE(p.ok());
  Alert a = std::get<Alert>(*p.value);
  EXPECT_EQ(a.device, 1);
  EXPECT_FALSE(a.busy);
  EXPECT_EQ(a.warning, "--");
  Alert fs;
  fs.device = 1;
  fs.axis = 1;
  fs.warning = "FS";
  const std::string line = format_alert(fs, true);
  p = parse_device_line(line, ChecksumPolicy::kRequired);
  ASSERT_TRUE(p.ok());
  EXPECT_EQ(std::get<Alert>(*p.value), fs);
  Info i2{3, 1, 9, "hello"};
  p = parse_device_line(format_info(i2, true), ChecksumPolicy::kRequired);
  ASSERT_TRUE(p.ok());
  EXPECT_EQ(std::get<Info>(*p.value), i2);
}

TEST(ZaberCodec, RejectsMalformedAndTruncatedLines) {
  EXPECT_EQ(error_of(""), ParseError::kEmpty);
  EXPECT_EQ(error_of("\r\n"), ParseError::kEmpty);
  EXPECT_EQ(error_of("01 1 OK IDLE -- 0"), ParseError::kUnknownStart);
  EXPECT_EQ(error_of("/1 1 get pos"), ParseError::kUnknownStart);  // a command is not a reply
  EXPECT_EQ(error_of("@01 1 OK IDLE --"), ParseError::kTruncated);
  EXPECT_EQ(error_of("@01 1 OK IDLE"), ParseError::kTruncated);
  EXPECT_EQ(error_of("@01 1 OK"), ParseError::kTruncated);
  EXPECT_EQ(error_of("@01"), ParseError::kTruncated);
  EXPECT_EQ(error_of("!01 1 IDLE"), ParseError::kTruncated);
  EXPECT_EQ(error_of("#01"), ParseError::kTruncated);
  EXPECT_EQ(error_of("@1 1 OK IDLE -- 0"), ParseError::kBadField);    // device is 2 digits
  EXPECT_EQ(error_of("@00 1 OK IDLE -- 0"), ParseError::kBadField);   // devices are 1..99
  EXPECT_EQ(error_of("@01 1 OK IDLE -- 0 "), ParseError::kBadField);  // trailing space
  EXPECT_EQ(error_of("@01  1 OK IDLE -- 0"), ParseError::kBadField);
  EXPECT_EQ(error_of("@01 1 OK IDLY -- 0"), ParseError::kBadField);
  EXPECT_EQ(error_of("@01 1 KO IDLE -- 0"), ParseError::kBadField);
  EXPECT_EQ(error_of("@01 1 OK IDLE F -- 0"), ParseError::kBadField);
  EXPECT_EQ(error_of("@01 1 OK IDLE fs 0"), ParseError::kBadField);
  EXPECT_EQ(error_of("@01 1 123 OK IDLE -- 0"), ParseError::kBadField);  // id is 0..99
  EXPECT_EQ(error_of("@01 1 OK IDLE -- 12:3"), ParseError::kBadField);   // half a checksum
  EXPECT_EQ(error_of("@01 1 OK IDLE -- 0\x01"), ParseError::kBadCharacter);
  EXPECT_EQ(error_of(std::string("@01 1 OK IDLE -- ") + std::string(300, '1')),
            ParseError::kTooLong);
  // Checksums: a wrong one, a missing one where required, one digit changed in the data.
  EXPECT_EQ(error_of("@01 1 OK BUSY -- 0:68"), ParseError::kBadChecksum);
  EXPECT_EQ(error_of("@01 1 OK BUSY -- 0", ChecksumPolicy::kRequired),
            ParseError::kMissingChecksum);
  EXPECT_EQ(error_of("@01 1 OK BUSY -- 1:67"), ParseError::kBadChecksum);
  // A reply truncated inside its data loses the checksum with it: with checksums required a
  // shortened position can never be read as a smaller number.
  Reply pos;
  pos.device = 1;
  pos.axis = 1;
  pos.message_id = 4;
  pos.accepted = true;
  pos.data = "1536000";
  const std::string full = format_reply(pos, true);
  for (std::size_t n = 1; n + 2 < full.size(); ++n) {
    const auto p = parse_device_line(full.substr(0, n), ChecksumPolicy::kRequired);
    EXPECT_FALSE(p.ok()) << full.substr(0, n);
  }
}

TEST(ZaberCodec, KeepsUnknownFlagsAndClassifiesThemByLetter) {
  Reply r = reply_of("@01 1 OK IDLE FZ 0");
  EXPECT_EQ(r.warning, "FZ");
  EXPECT_EQ(describe_flag("FZ").severity, WarningSeverity::kFault);
  EXPECT_EQ(describe_flag("WZ").severity, WarningSeverity::kWarning);
  EXPECT_EQ(describe_flag("NZ").severity, WarningSeverity::kNotice);
  EXPECT_EQ(run_stopping_error("FZ"), TurntableErrc::kFault);
  EXPECT_EQ(run_stopping_error("NZ"), std::nullopt);
  EXPECT_EQ(run_stopping_error("FS"), TurntableErrc::kStalled);
  EXPECT_EQ(run_stopping_error("FD"), TurntableErrc::kDriverDisabled);
  EXPECT_EQ(run_stopping_error("FQ"), TurntableErrc::kEncoderError);
  EXPECT_EQ(run_stopping_error("WV"), TurntableErrc::kSupplyVoltage);
  EXPECT_EQ(run_stopping_error("WT"), TurntableErrc::kOverTemperature);
  EXPECT_EQ(run_stopping_error("NI"), std::nullopt);
  EXPECT_EQ(run_stopping_error("WR"), std::nullopt);
  const auto flags = parse_warning_list("04 NI FZ WR FS");
  ASSERT_TRUE(flags);
  const StageWarnings w = describe_flags(*flags);
  ASSERT_EQ(w.active.size(), 4u);
  EXPECT_EQ(w.active[0].code, "FS");  // priority order: known faults, unknown fault, WR, NI
  EXPECT_EQ(w.active[1].code, "FZ");
  EXPECT_EQ(w.active[2].code, "WR");
  EXPECT_EQ(w.active[3].code, "NI");
  EXPECT_TRUE(w.has_fault());
  EXPECT_TRUE(w.has(StageCondition::kStall));
  EXPECT_EQ(parse_warning_list("00"), std::vector<std::string>{});
  EXPECT_FALSE(parse_warning_list("02 FS"));
  EXPECT_FALSE(parse_warning_list("01 F"));
  EXPECT_FALSE(parse_warning_list("1 FS"));
  EXPECT_EQ(parse_reject_reason("NEWREASON"), RejectReason::kUnknown);
  for (const FlagInfo& f : known_flags()) EXPECT_EQ(find_flag(f.code), &f);
}

TEST(ZaberCodec, MatchesRepliesOutOfOrderAndCountsStrays) {
  ReplyMatcher m;
  m.expect({1, 1, 5});
  m.expect({1, 1, 6});
  m.expect({1, 0, 7});
  m.expect({0, 0, 8});  // to all devices: any device answers
  auto make = [](int dev, int axis, int id) {
    Reply r;
    r.device = dev;
    r.axis = axis;
    r.message_id = id;
    r.accepted = true;
    r.data = "0";
    return r;
  };
  EXPECT_EQ(m.match(make(1, 0, 7)), (ReplyMatcher::Key{1, 0, 7}));
  EXPECT_EQ(m.match(make(1, 1, 6)), (ReplyMatcher::Key{1, 1, 6}));
  EXPECT_FALSE(m.match(make(1, 1, 6)));  // duplicate: a stray now
  EXPECT_FALSE(m.match(make(2, 1, 5)));  // another device's
  EXPECT_FALSE(m.match(make(1, 0, 5)));  // another axis
  EXPECT_EQ(m.match(make(4, 0, 8)), (ReplyMatcher::Key{0, 0, 8}));
  EXPECT_EQ(m.match(make(1, 1, 5)), (ReplyMatcher::Key{1, 1, 5}));
  EXPECT_EQ(m.outstanding(), 0u);
}

TEST(ZaberLineSplitter, SeparatesRepliesAlertsAndNoise) {
  LineSplitter s("@#!");
  std::vector<std::string> lines;
  auto sink = [&](std::string_view l) { lines.emplace_back(l); };
  // Noise before a message, an alert between two replies, CR LF and bare LF, split reads.
  const std::string stream =
      "\x7f\xff garbage@01 1 05 OK BUSY -- 10\r\n!01 1 IDLE FS\r\n@01 1 06 OK IDLE FS 12\n";
  s.feed(bytes(stream.substr(0, 20)), sink);
  s.feed(bytes(stream.substr(20)), sink);
  ASSERT_EQ(lines.size(), 3u);
  EXPECT_EQ(lines[0], "@01 1 05 OK BUSY -- 10");
  EXPECT_EQ(lines[1], "!01 1 IDLE FS");
  EXPECT_EQ(lines[2], "@01 1 06 OK IDLE FS 12");
  EXPECT_EQ(s.noise_bytes(), 10u);
  // A lost LF: the next start character ends the line; the partial line still parses when it
  // is whole (it checks), the rest goes on normally.
  lines.clear();
  Reply a;
  a.device = 1;
  a.axis = 1;
  a.message_id = 9;
  a.accepted = true;
  a.data = "77";
  std::string first = format_reply(a, true);
  first.pop_back();  // drop LF
  first.pop_back();  // and CR
  s.feed(bytes(first + format_reply(a, true)), sink);
  ASSERT_EQ(lines.size(), 2u);
  EXPECT_TRUE(parse_device_line(lines[0], ChecksumPolicy::kRequired).ok());
  EXPECT_TRUE(parse_device_line(lines[1], ChecksumPolicy::kRequired).ok());
  // An overlong line is dropped whole, and the next one is intact.
  lines.clear();
  s.feed(bytes("@" + std::string(1000, '1') + "\r\n@01 1 OK IDLE -- 0\r\n"), sink);
  ASSERT_EQ(lines.size(), 1u);
  EXPECT_EQ(lines[0], "@01 1 OK IDLE -- 0");
  EXPECT_EQ(s.overlong_lines(), 1u);
}

TEST(ZaberLineSplitter, InterleavedAlertsNeverDisturbReplyMatching) {
  // Replies arrive out of order with alerts and info in between; every reply lands on its
  // request, the alerts are seen as alerts.
  LineSplitter s("@#!");
  ReplyMatcher m;
  for (int id = 10; id < 14; ++id) m.expect({1, 1, id});
  int alerts = 0;
  int infos = 0;
  std::vector<int> matched;
  auto sink = [&](std::string_view l) {
    const auto p = parse_device_line(l, ChecksumPolicy::kRequired);
    ASSERT_TRUE(p.ok()) << l;
    if (const auto* r = std::get_if<Reply>(&*p.value)) {
      const auto k = m.match(*r);
      ASSERT_TRUE(k);
      matched.push_back(k->message_id);
    } else if (std::holds_alternative<Alert>(*p.value)) {
      ++alerts;
    } else {
      ++infos;
    }
  };
  std::string wire;
  Alert al;
  al.device = 1;
  al.axis = 1;
  for (int id : {12, 10, 13, 11}) {
    Reply r;
    r.device = 1;
    r.axis = 1;
    r.message_id = id;
    r.accepted = true;
    r.data = std::to_string(id * 100);
    wire += format_reply(r, true) + format_alert(al, true) + format_info({1, 1, id, "x"}, true);
  }
  s.feed(bytes(wire), sink);
  EXPECT_EQ(matched, (std::vector<int>{12, 10, 13, 11}));
  EXPECT_EQ(alerts, 4);
  EXPECT_EQ(infos, 4);
  EXPECT_EQ(m.outstanding(), 0u);
}

}  // namespace
}  // namespace imurig::rig::zaber
