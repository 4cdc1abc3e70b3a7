// CRC-32 and CRC-32C against the published check values and zlib semantics; the residue property
// that rules a plain CRC-32 out as a file check value (PROTOCOL.md §3.10); COBS against the
// reference examples (Cheshire & Baker 1999 / the Wikipedia table) and random round trips.
#include <gtest/gtest.h>

#include <random>
#include <string_view>
#include <vector>

#include "firmware-protocol/cobs.hpp"
#include "firmware-protocol/crc32.hpp"
#include "firmware-protocol/crc32c.hpp"
#include "tests/firmware-protocol/proto_test_util.hpp"

namespace imurig::fw {
namespace {

std::vector<std::uint8_t> bytes_of(std::string_view s) {
  return {s.begin(), s.end()};
}

TEST(Crc32, CheckValue) {
  EXPECT_EQ(crc32(bytes_of("123456789")), 0xCBF43926u);
  EXPECT_EQ(crc32({}), 0u);
  EXPECT_EQ(crc32(bytes_of("The quick brown fox jumps over the lazy dog")), 0x414FA339u);
}

TEST(Crc32, IncrementalEqualsWholeForEverySplit) {
  std::mt19937_64 rng(11);
  const auto data = test::random_bytes(rng, 300);
  const std::uint32_t whole = crc32(data);
  for (std::size_t cut = 0; cut <= data.size(); ++cut) {
    const std::span<const std::uint8_t> all(data);
    EXPECT_EQ(crc32(all.subspan(cut), crc32(all.first(cut))), whole) << cut;
  }
}

TEST(Crc32c, CheckValue) {
  // RFC 3720 appendix B.4 and the CRC catalogue's CRC-32/ISCSI check value.
  EXPECT_EQ(crc32c(bytes_of("123456789")), 0xE3069283u);
  EXPECT_EQ(crc32c({}), 0u);
  EXPECT_EQ(crc32c(std::vector<std::uint8_t>(32, 0x00)), 0x8A9136AAu);
  EXPECT_EQ(crc32c(std::vector<std::uint8_t>(32, 0xFF)), 0x62A8AB43u);
}

TEST(Crc32c, IncrementalEqualsWholeForEverySplit) {
  std::mt19937_64 rng(12);
  const auto data = test::random_bytes(rng, 300);
  const std::uint32_t whole = crc32c(data);
  for (std::size_t cut = 0; cut <= data.size(); ++cut) {
    const std::span<const std::uint8_t> all(data);
    EXPECT_EQ(crc32c(all.subspan(cut), crc32c(all.first(cut))), whole) << cut;
  }
}

// Random 508-byte data followed by its own CRC-32, little endian: a recording block's shape.
std::vector<std::uint8_t> self_checked_block(std::mt19937_64& rng) {
  std::vector<std::uint8_t> b = test::random_bytes(rng, 508);
  const std::uint32_t c = crc32(b);
  for (int i = 0; i < 4; ++i) b.push_back(static_cast<std::uint8_t>(c >> (8 * i)));
  return b;
}

TEST(Crc32, ChainedOverSelfCheckedBlocksDependsOnlyOnTheirCount) {
  // The residue property: whatever the blocks hold, CRC-32 over them is the same. This is why
  // the listing's file check is not a CRC-32 (PROTOCOL.md §3.10).
  std::mt19937_64 rng(13);
  std::uint32_t a = 0, b = 0, ca = 0, cb = 0;
  for (int i = 0; i < 7; ++i) {
    const auto x = self_checked_block(rng);
    const auto y = self_checked_block(rng);
    a = crc32(x, a);
    b = crc32(y, b);
    ca = crc32c(x, ca);
    cb = crc32c(y, cb);
  }
  EXPECT_EQ(a, b);
  EXPECT_NE(ca, cb);
}

struct CobsVector {
  std::vector<std::uint8_t> raw;
  std::vector<std::uint8_t> encoded;
};

std::vector<std::uint8_t> run(std::uint8_t from, std::size_t n) {
  std::vector<std::uint8_t> v(n);
  for (std::size_t i = 0; i < n; ++i) v[i] = static_cast<std::uint8_t>(from + i);
  return v;
}

std::vector<std::uint8_t> cat(std::initializer_list<std::vector<std::uint8_t>> parts) {
  std::vector<std::uint8_t> v;
  for (const auto& p : parts) v.insert(v.end(), p.begin(), p.end());
  return v;
}

TEST(Cobs, ReferenceExamples) {
  const std::vector<CobsVector> vectors = {
      {{}, {0x01}},
      {{0x00}, {0x01, 0x01}},
      {{0x00, 0x00}, {0x01, 0x01, 0x01}},
      {{0x00, 0x11, 0x00}, {0x01, 0x02, 0x11, 0x01}},
      {{0x11, 0x22, 0x00, 0x33}, {0x03, 0x11, 0x22, 0x02, 0x33}},
      {{0x11, 0x22, 0x33, 0x44}, {0x05, 0x11, 0x22, 0x33, 0x44}},
      {{0x11, 0x00, 0x00, 0x00}, {0x02, 0x11, 0x01, 0x01, 0x01}},
      // 254 non-zero bytes: one full block, no trailing empty block (canonical form).
      {run(0x01, 254), cat({{0xFF}, run(0x01, 254)})},
      {cat({{0x00}, run(0x01, 254)}), cat({{0x01, 0xFF}, run(0x01, 254)})},
      {run(0x01, 255), cat({{0xFF}, run(0x01, 254), {0x02, 0xFF}})},
      {cat({run(0x02, 254), {0x00}}), cat({{0xFF}, run(0x02, 254), {0x01, 0x01}})},
  };
  for (const auto& v : vectors) {
    std::vector<std::uint8_t> out(cobs_max_encoded_size(v.raw.size()));
    const std::size_t n = cobs_encode(v.raw, out);
    out.resize(n);
    EXPECT_EQ(out, v.encoded) << "raw size " << v.raw.size();
    std::vector<std::uint8_t> back(v.raw.size() + 1);
    const auto m = cobs_decode(v.encoded, back);
    ASSERT_TRUE(m.has_value());
    back.resize(*m);
    EXPECT_EQ(back, v.raw);
  }
}

TEST(Cobs, DecoderAcceptsTrailingEmptyBlockAfterFullBlock) {
  // Some encoders emit 0x01 after a final 0xFF block; it stands for no data.
  const auto encoded = cat({{0xFF}, run(0x01, 254), {0x01}});
  std::vector<std::uint8_t> back(300);
  const auto n = cobs_decode(encoded, back);
  ASSERT_TRUE(n.has_value());
  EXPECT_EQ(*n, 254u);
}

TEST(Cobs, RandomRoundTripsStayWithinTheOverheadBound) {
  std::mt19937_64 rng(12);
  for (int trial = 0; trial < 400; ++trial) {
    const std::size_t n = static_cast<std::size_t>(rng() % 2000);
    auto raw = test::random_bytes(rng, n);
    if (trial % 3 == 0) {
      for (auto& b : raw) b = static_cast<std::uint8_t>(b | 1u);  // zero-free: worst overhead
    }
    std::vector<std::uint8_t> enc(cobs_max_encoded_size(n));
    const std::size_t m = cobs_encode(raw, enc);
    ASSERT_GT(m, 0u);
    ASSERT_LE(m, cobs_max_encoded_size(n));
    enc.resize(m);
    for (std::uint8_t b : enc) ASSERT_NE(b, 0);
    std::vector<std::uint8_t> back(n);
    const auto k = cobs_decode(enc, back);
    ASSERT_TRUE(k.has_value());
    back.resize(*k);
    ASSERT_EQ(back, raw);
  }
}

TEST(Cobs, RejectsMalformedInput) {
  std::vector<std::uint8_t> out(16);
  const std::vector<std::uint8_t> with_zero = {0x02, 0x00};
  EXPECT_FALSE(cobs_decode(with_zero, out).has_value());
  const std::vector<std::uint8_t> overrun = {0x05, 0x11, 0x22};
  EXPECT_FALSE(cobs_decode(overrun, out).has_value());
  const std::vector<std::uint8_t> fits = {0x05, 0x11, 0x22, 0x33, 0x44};
  std::vector<std::uint8_t> small(3);
  EXPECT_FALSE(cobs_decode(fits, small).has_value());
}

TEST(Cobs, EncoderReportsTooSmallOutput) {
  const std::vector<std::uint8_t> raw = {1, 2, 3, 4};
  std::vector<std::uint8_t> out(4);
  EXPECT_EQ(cobs_encode(raw, out), 0u);
  out.resize(5);
  EXPECT_EQ(cobs_encode(raw, out), 5u);
}

}  // namespace
}  // namespace imurig::fw
