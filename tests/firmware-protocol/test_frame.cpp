// Frame encoding and the streaming decoder: byte by byte, random splits, garbage before, between
// and inside frames, maximum-size frames, over-long and forged frames. Seeds are fixed.
#include <gtest/gtest.h>

#include <random>
#include <vector>

#include "firmware-protocol/crc32.hpp"
#include "firmware-protocol/frame.hpp"
#include "firmware-protocol/frame_decoder.hpp"
#include "tests/firmware-protocol/proto_test_util.hpp"

namespace imurig::fw {
namespace {

using test::FrameCollector;

std::vector<std::uint8_t> frame_bytes(MessageType type, std::uint16_t id,
                                      std::span<const std::uint8_t> payload) {
  std::vector<std::uint8_t> out(max_encoded_frame_size(payload.size()));
  const std::size_t n = encode_frame(type, id, payload, out);
  EXPECT_GT(n, 0u);
  out.resize(n);
  return out;
}

struct Sent {
  MessageType type;
  std::uint16_t id;
  std::vector<std::uint8_t> payload;
};

std::vector<Sent> some_frames(std::mt19937_64& rng, int count) {
  std::vector<Sent> v;
  for (int i = 0; i < count; ++i) {
    std::size_t n = static_cast<std::size_t>(rng() % 600);
    if (i % 7 == 3) n = kMaxPayloadSize;
    if (i % 11 == 5) n = 0;
    v.push_back({static_cast<MessageType>(0x81 + i % 12), static_cast<std::uint16_t>(1 + i),
                 test::random_bytes(rng, n)});
  }
  return v;
}

void expect_same(const std::vector<Sent>& sent, const FrameCollector& got) {
  ASSERT_EQ(got.frames.size(), sent.size());
  for (std::size_t i = 0; i < sent.size(); ++i) {
    EXPECT_EQ(got.frames[i].header.type, sent[i].type) << i;
    EXPECT_EQ(got.frames[i].header.request_id, sent[i].id) << i;
    EXPECT_EQ(got.frames[i].header.version, kProtocolVersion);
    EXPECT_EQ(got.frames[i].header.payload_size, sent[i].payload.size());
    EXPECT_EQ(got.frames[i].payload, sent[i].payload) << i;
  }
}

TEST(Frame, LayoutIsHeaderPayloadCrcUnderCobs) {
  const std::vector<std::uint8_t> payload = {0x10, 0x00, 0x20};
  const auto wire = frame_bytes(MessageType::kStatusRequest, 0x1234, payload);
  ASSERT_EQ(wire.back(), 0x00);
  for (std::size_t i = 0; i + 1 < wire.size(); ++i) EXPECT_NE(wire[i], 0x00);
  std::vector<std::uint8_t> raw(64);
  const auto n = cobs_decode(std::span(wire).first(wire.size() - 1), raw);
  ASSERT_TRUE(n.has_value());
  raw.resize(*n);
  const std::vector<std::uint8_t> head = {0x02, 0x07, 0x34, 0x12, 0x03, 0x00, 0x10, 0x00, 0x20};
  ASSERT_EQ(raw.size(), head.size() + 4);
  EXPECT_TRUE(std::equal(head.begin(), head.end(), raw.begin()));
  const std::uint32_t crc = crc32(head);
  EXPECT_EQ(raw[9], crc & 0xFF);
  EXPECT_EQ(raw[12], crc >> 24);
}

TEST(Frame, EncoderRefusesOversizePayloadAndSmallBuffers) {
  std::vector<std::uint8_t> payload(kMaxPayloadSize + 1, 0x55);
  std::vector<std::uint8_t> out(2 * kMaxEncodedFrameSize);
  EXPECT_EQ(encode_frame(MessageType::kReadBlockResponse, 1, payload, out), 0u);
  payload.resize(kMaxPayloadSize);
  const std::size_t n = encode_frame(MessageType::kReadBlockResponse, 1, payload, out);
  EXPECT_GT(n, 0u);
  EXPECT_LE(n, kMaxEncodedFrameSize);
  std::vector<std::uint8_t> tight(n - 1);
  EXPECT_EQ(encode_frame(MessageType::kReadBlockResponse, 1, payload, tight), 0u);
  std::vector<std::uint8_t> exact(n);
  EXPECT_EQ(encode_frame(MessageType::kReadBlockResponse, 1, payload, exact), n);
}

TEST(FrameDecoder, ByteByByte) {
  std::mt19937_64 rng(21);
  const auto sent = some_frames(rng, 30);
  FrameCollector got;
  for (const auto& s : sent) {
    for (std::uint8_t b : frame_bytes(s.type, s.id, s.payload)) got.feed(std::span(&b, 1));
  }
  expect_same(sent, got);
  EXPECT_TRUE(got.errors.empty());
  EXPECT_EQ(got.decoder->stats().frames, sent.size());
  EXPECT_EQ(got.decoder->stats().discarded_bytes, 0u);
}

TEST(FrameDecoder, RandomSplits) {
  std::mt19937_64 rng(22);
  const auto sent = some_frames(rng, 40);
  std::vector<std::uint8_t> stream;
  for (const auto& s : sent) {
    const auto f = frame_bytes(s.type, s.id, s.payload);
    stream.insert(stream.end(), f.begin(), f.end());
  }
  for (int trial = 0; trial < 20; ++trial) {
    FrameCollector got;
    std::size_t pos = 0;
    while (pos < stream.size()) {
      const std::size_t n = std::min<std::size_t>(1 + rng() % 700, stream.size() - pos);
      got.feed(std::span(stream).subspan(pos, n));
      pos += n;
    }
    expect_same(sent, got);
    EXPECT_TRUE(got.errors.empty());
  }
}

TEST(FrameDecoder, GarbageBeforeAndBetweenFramesCostsNoFrame) {
  std::mt19937_64 rng(23);
  const auto sent = some_frames(rng, 30);
  std::vector<std::uint8_t> stream;
  for (const auto& s : sent) {
    // Line noise of any content (zeros included), then the 0x00 a sender puts after silence.
    const auto noise = test::random_bytes(rng, rng() % 200);
    stream.insert(stream.end(), noise.begin(), noise.end());
    stream.push_back(kFrameDelimiter);
    const auto f = frame_bytes(s.type, s.id, s.payload);
    stream.insert(stream.end(), f.begin(), f.end());
  }
  FrameCollector got;
  got.feed(stream);
  expect_same(sent, got);  // noise never decodes as a frame (CRC), every real frame survives
  EXPECT_GT(got.decoder->stats().discarded_bytes, 0u);
}

TEST(FrameDecoder, GarbageInsideAFrameLosesOnlyThatFrame) {
  std::mt19937_64 rng(24);
  const auto sent = some_frames(rng, 60);
  std::vector<std::uint8_t> stream;
  std::vector<Sent> expected;
  for (std::size_t i = 0; i < sent.size(); ++i) {
    auto f = frame_bytes(sent[i].type, sent[i].id, sent[i].payload);
    if (i % 3 == 1) {
      const int kind = static_cast<int>(i % 4);
      const std::size_t at = rng() % (f.size() - 1);
      if (kind == 0) {
        f[at] = static_cast<std::uint8_t>(f[at] ^ (1u << (rng() % 8)));  // bit flip
      } else if (kind == 1) {
        f.erase(f.begin() + static_cast<std::ptrdiff_t>(at));  // dropped byte
      } else {
        const auto junk = test::random_bytes(rng, 1 + rng() % 20);  // inserted junk
        f.insert(f.begin() + static_cast<std::ptrdiff_t>(at), junk.begin(), junk.end());
      }
    } else {
      expected.push_back(sent[i]);
    }
    stream.insert(stream.end(), f.begin(), f.end());
  }
  FrameCollector got;
  got.feed(stream);
  expect_same(expected, got);
  EXPECT_FALSE(got.errors.empty());
}

TEST(FrameDecoder, MaximumSizeFramesInAnySplit) {
  std::mt19937_64 rng(25);
  std::vector<Sent> sent;
  for (int i = 0; i < 4; ++i) {
    auto p = test::random_bytes(rng, kMaxPayloadSize);
    if (i == 1) std::fill(p.begin(), p.end(), 0x00);  // all zeros: every byte is a block
    if (i == 2) std::fill(p.begin(), p.end(), 0xFF);  // no zeros: worst-case COBS overhead
    sent.push_back({MessageType::kReadBlockResponse, static_cast<std::uint16_t>(100 + i), p});
  }
  std::vector<std::uint8_t> stream;
  for (const auto& s : sent) {
    const auto f = frame_bytes(s.type, s.id, s.payload);
    EXPECT_LE(f.size(), kMaxEncodedFrameSize);
    stream.insert(stream.end(), f.begin(), f.end());
  }
  FrameCollector got;
  for (std::size_t pos = 0; pos < stream.size();) {
    const std::size_t n = std::min<std::size_t>(1 + rng() % 97, stream.size() - pos);
    got.feed(std::span(stream).subspan(pos, n));
    pos += n;
  }
  expect_same(sent, got);
}

/// A hand-built frame with arbitrary header fields and a correct CRC.
std::vector<std::uint8_t> forged(std::uint8_t version, std::uint8_t type, std::uint16_t size_field,
                                 std::size_t payload_size, std::uint32_t crc_xor = 0) {
  std::vector<std::uint8_t> raw = {version,
                                   type,
                                   0x07,
                                   0x00,
                                   static_cast<std::uint8_t>(size_field),
                                   static_cast<std::uint8_t>(size_field >> 8)};
  raw.resize(6 + payload_size, 0xAB);
  const std::uint32_t crc = crc32(raw) ^ crc_xor;
  for (int i = 0; i < 4; ++i) raw.push_back(static_cast<std::uint8_t>(crc >> (8 * i)));
  std::vector<std::uint8_t> wire(cobs_max_encoded_size(raw.size()) + 1);
  const std::size_t n = cobs_encode(raw, wire);
  wire[n] = 0;
  wire.resize(n + 1);
  return wire;
}

TEST(FrameDecoder, ReportsEachErrorAsAValueAndResyncs) {
  const std::vector<std::uint8_t> good = frame_bytes(MessageType::kStatusRequest, 9, {});
  struct Case {
    std::vector<std::uint8_t> bytes;
    FrameStatus expected;
  };
  const std::vector<Case> cases = {
      {{0x05, 0x11, 0x00}, FrameStatus::kCobsError},          // block cut by the delimiter
      {{0x03, 0x11, 0x22, 0x00}, FrameStatus::kTooShort},     // 2 bytes
      {forged(2, 0x07, 5, 4), FrameStatus::kLengthMismatch},  // header says 5, carries 4
      {forged(2, 0x07, 2, 4), FrameStatus::kLengthMismatch},  // more bytes than announced
      {forged(2, 0x07, kMaxPayloadSize + 1, 0), FrameStatus::kTooLong},
      {forged(2, 0x07, 3, 3, 0x00010000), FrameStatus::kCrcMismatch},
      {forged(1, 0x07, 0, 0), FrameStatus::kUnsupportedVersion},  // a version-1 peer
      {forged(3, 0x07, 0, 0), FrameStatus::kUnsupportedVersion},
      {forged(0, 0x07, 0, 0), FrameStatus::kUnsupportedVersion},
  };
  for (const auto& c : cases) {
    FrameCollector got;
    got.feed(c.bytes);
    got.feed(good);
    ASSERT_EQ(got.errors.size(), 1u) << static_cast<int>(c.expected);
    EXPECT_EQ(got.errors[0], c.expected);
    ASSERT_EQ(got.frames.size(), 1u) << "the next frame decodes";
    EXPECT_EQ(got.frames[0].header.request_id, 9);
  }
}

TEST(FrameDecoder, NewerVersionKeepsTheHeaderForTheErrorAnswer) {
  StaticFrameDecoder<> d;
  const auto wire = forged(7, 0x42, 3, 3);
  FrameStatus last = FrameStatus::kNeedMore;
  for (std::uint8_t b : wire) last = d->push(b);
  EXPECT_EQ(last, FrameStatus::kUnsupportedVersion);
  EXPECT_EQ(d->frame().header.version, 7);
  EXPECT_EQ(to_byte(d->frame().header.type), 0x42);
  EXPECT_EQ(d->frame().header.request_id, 7);
  EXPECT_EQ(d->stats().version_errors, 1u);
}

TEST(FrameDecoder, SmallBufferRejectsLongFramesEarlyAndRecovers) {
  StaticFrameDecoder<64> small;
  std::vector<std::uint8_t> big(200, 0x11);
  std::vector<std::uint8_t> stream = frame_bytes(MessageType::kReadBlockResponse, 1, big);
  const auto ok = frame_bytes(MessageType::kIdentifyRequest, 2, {});
  stream.insert(stream.end(), ok.begin(), ok.end());
  std::vector<FrameStatus> seen;
  for (std::uint8_t b : stream) {
    const FrameStatus s = small->push(b);
    if (s != FrameStatus::kNeedMore) seen.push_back(s);
  }
  ASSERT_EQ(seen.size(), 2u);
  EXPECT_EQ(seen[0], FrameStatus::kTooLong);  // reported once the header announced 200 bytes
  EXPECT_EQ(seen[1], FrameStatus::kFrame);
  EXPECT_EQ(small->frame().header.request_id, 2);
}

TEST(FrameDecoder, EmptyFramesBetweenDelimitersAreIgnored) {
  FrameCollector got;
  const std::vector<std::uint8_t> zeros(10, 0x00);
  got.feed(zeros);
  got.feed(frame_bytes(MessageType::kIdentifyRequest, 3, {}));
  got.feed(zeros);
  EXPECT_TRUE(got.errors.empty());
  EXPECT_EQ(got.frames.size(), 1u);
}

TEST(FrameDecoder, RandomNoiseNeverYieldsAFrameOrCrashes) {
  std::mt19937_64 rng(26);
  FrameCollector got;
  for (int i = 0; i < 200; ++i) got.feed(test::random_bytes(rng, 1 + rng() % 3000));
  // A false frame needs a matching CRC-32 and length field: 1 in ~2^32 per candidate.
  EXPECT_TRUE(got.frames.empty());
  EXPECT_FALSE(got.errors.empty());
}

TEST(FrameDecoder, ResetDropsAPartialFrame) {
  FrameCollector got;
  const auto f = frame_bytes(MessageType::kIdentifyRequest, 4, {});
  got.feed(std::span(f).first(5));
  got.decoder->reset();
  got.feed(f);
  EXPECT_TRUE(got.errors.empty());
  ASSERT_EQ(got.frames.size(), 1u);
  EXPECT_EQ(got.frames[0].header.request_id, 4);
}

}  // namespace
}  // namespace imurig::fw
