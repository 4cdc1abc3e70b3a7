// SHA-256 against the FIPS 180-2 example vectors, CRC-32 against its check value and the download
// protocol's implementation, and the two kinds of uuid.
#include <gtest/gtest.h>

#include <set>
#include <string>

#include "db/sha256.hpp"
#include "db/uuid.hpp"
#include "firmware-protocol/crc32.hpp"
#include "tests/db/db_test_support.hpp"

namespace imurig::db {
namespace {

TEST(Sha256, FipsExampleVectors) {
  EXPECT_EQ(sha256_hex(""), "e3b0c44298fc1c149afbf4c8996fb92427ae41e4649b934ca495991b7852b855");
  EXPECT_EQ(sha256_hex("abc"), "ba7816bf8f01cfea414140de5dae2223b00361a396177a9cb410ff61f20015ad");
  EXPECT_EQ(sha256_hex("abcdbcdecdefdefgefghfghighijhijkijkljklmklmnlmnomnopnopq"),
            "248d6a61d20638b8e5c026930c3e6039a33ce45964ff2167f6ecedd419db06c1");
  const std::string million(1'000'000, 'a');
  EXPECT_EQ(sha256_hex(million),
            "cdc76e5c9914fb9281a1c7e284d73e67f1809a48a497200e046d39ccc7112cd0");
}

TEST(Sha256, IncrementalEqualsOneShotAtEveryBlockBoundary) {
  const auto bytes = test::recording_bytes(300, 5);
  const std::string text(bytes.begin(), bytes.end());
  for (std::size_t len = 0; len <= text.size(); ++len) {
    for (const std::size_t split : {std::size_t{0}, len / 2, len}) {
      Sha256 h;
      h.update(std::string_view(text).substr(0, split));
      h.update(std::string_view(text).substr(split, len - split));
      ASSERT_EQ(to_hex(h.finish()), sha256_hex(std::string_view(text).substr(0, len)))
          << "len " << len << " split " << split;
    }
  }
}

TEST(Crc32, TheStoreUsesTheDownloadProtocolsCrcIncrementally) {
  // recordings.crc32 is fw::crc32 over the stored bytes, zlib's (the module's listing reports a
  // CRC-32C instead, PROTOCOL.md §3.10), so the check value and the chaining the store relies on
  // are asserted here.
  const std::string check = "123456789";
  const std::span<const std::uint8_t> check_bytes(
      reinterpret_cast<const std::uint8_t*>(check.data()), check.size());
  EXPECT_EQ(fw::crc32(check_bytes), 0xCBF43926u);
  EXPECT_EQ(fw::crc32(std::span<const std::uint8_t>()), 0u);
  const auto bytes = test::recording_bytes(100'000, 3);
  const std::span<const std::uint8_t> all(bytes);
  EXPECT_EQ(fw::crc32(all.subspan(777), fw::crc32(all.first(777))), fw::crc32(all));
}

TEST(Uuid, RandomUuidsAreVersion4AndDistinct) {
  std::set<std::string> seen;
  for (int i = 0; i < 1000; ++i) {
    const std::string u = random_uuid();
    ASSERT_TRUE(is_uuid(u)) << u;
    EXPECT_EQ(u[14], '4') << u;
    seen.insert(u);
  }
  EXPECT_EQ(seen.size(), 1000u);
}

TEST(Uuid, NameBasedUuidsAreVersion8AndReproducible) {
  const std::string a = name_based_uuid("imurig campaign seed=7 ordinal=1");
  EXPECT_TRUE(is_uuid(a)) << a;
  EXPECT_EQ(a[14], '8');
  EXPECT_EQ(a, name_based_uuid("imurig campaign seed=7 ordinal=1"));
  EXPECT_NE(a, name_based_uuid("imurig campaign seed=7 ordinal=2"));
  // The first 16 bytes of SHA-256("abc") with the version and variant bits set.
  EXPECT_EQ(name_based_uuid("abc"), "ba7816bf-8f01-8fea-8141-40de5dae2223");
}

TEST(Uuid, Validation) {
  EXPECT_TRUE(is_uuid("ba7816bf-8f01-8fea-8141-40de5dae2223"));
  EXPECT_FALSE(is_uuid("BA7816BF-8F01-8FEA-8141-40DE5DAE2223"));
  EXPECT_FALSE(is_uuid("ba7816bf-8f01-8fea-c141-40de5dae2223"));  // variant 110x
  EXPECT_FALSE(is_uuid("ba7816bf8f018fea814140de5dae2223"));
}

}  // namespace
}  // namespace imurig::db
