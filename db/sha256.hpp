// SHA-256 (FIPS 180-4), used to fingerprint a campaign's sequence text (campaigns.sequence_sha256)
// so identical sequences are found by hash across campaigns, and to derive deterministic ids.
// Written here because the rig links no crypto library; it is checked against the FIPS 180-2
// appendix vectors in tests/db/test_hashes.cpp. Not for secrets (not constant-time).
#pragma once

#include <array>
#include <cstdint>
#include <span>
#include <string>
#include <string_view>

namespace imurig::db {

using Sha256Digest = std::array<std::uint8_t, 32>;

class Sha256 {
 public:
  Sha256();
  void update(std::span<const std::uint8_t> data);
  void update(std::string_view text);
  /// Finishes the hash; the object must not be updated afterwards.
  Sha256Digest finish();

 private:
  void compress(const std::uint8_t* block);

  std::array<std::uint32_t, 8> state_;
  std::array<std::uint8_t, 64> buffer_{};
  std::size_t buffered_ = 0;
  std::uint64_t total_bytes_ = 0;
};

Sha256Digest sha256(std::string_view text);
/// Lowercase hex, 64 characters (what `sha256sum` prints).
std::string sha256_hex(std::string_view text);
std::string to_hex(std::span<const std::uint8_t> bytes);

}  // namespace imurig::db
