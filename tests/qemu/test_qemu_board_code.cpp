// Host tests of the QEMU image's portable pieces: the motion feed's framing (shared by the host's
// feeder and the image) and the RAM-disk storage (no hardware in it, so it compiles for the host
// as well; tests/CMakeLists.txt adds its source).
#include <gtest/gtest.h>

#include <array>
#include <cstdint>
#include <numeric>
#include <vector>

#include "firmware-protocol/qemu-mps2/motion_feed.hpp"
#include "firmware-protocol/qemu-mps2/ram_storage.hpp"

namespace imurig::mps2 {
namespace {

using fw::hal::Status;

MotionStep sample_step() {
  MotionStep s;
  s.sim_time_us = 0x0123456789ull;
  s.omega_b_rps = {0.01f, -0.02f, -1.5707964f};
  s.specific_force_b_mps2 = {-0.2467f, 0.0f, 9.80665f};
  s.field_b_uT = {5.0f, -8.0f, -18.5f};
  return s;
}

std::optional<MotionStep> decode_all(MotionFeedDecoder& d, std::span<const std::uint8_t> bytes) {
  std::optional<MotionStep> last;
  for (std::uint8_t b : bytes) {
    if (auto s = d.push(b)) last = s;
  }
  return last;
}

TEST(MotionFeed, StepRoundTripsBitExact) {
  std::array<std::uint8_t, kFeedEncodedSize> wire{};
  const std::size_t n = encode_motion_step(sample_step(), wire);
  ASSERT_GT(n, kFeedRawSize);
  EXPECT_EQ(wire[n - 1], 0x00);
  MotionFeedDecoder d;
  const auto got = decode_all(d, std::span(wire).first(n));
  ASSERT_TRUE(got);
  const MotionStep want = sample_step();
  EXPECT_EQ(got->sim_time_us, want.sim_time_us);
  EXPECT_EQ(got->omega_b_rps, want.omega_b_rps);
  EXPECT_EQ(got->specific_force_b_mps2, want.specific_force_b_mps2);
  EXPECT_EQ(got->field_b_uT, want.field_b_uT);
  EXPECT_EQ(d.rejected(), 0u);
}

TEST(MotionFeed, CorruptStepIsDroppedAndTheNextOneDecodes) {
  std::array<std::uint8_t, kFeedEncodedSize> wire{};
  const std::size_t n = encode_motion_step(sample_step(), wire);
  std::vector<std::uint8_t> line(wire.begin(), wire.begin() + static_cast<long>(n));
  line[10] ^= 0x40;  // one flipped bit: the CRC fails
  MotionFeedDecoder d;
  EXPECT_FALSE(decode_all(d, line));
  EXPECT_EQ(d.rejected(), 1u);
  std::vector<std::uint8_t> noise(300, 0x5A);  // longer than a step, no delimiter
  EXPECT_FALSE(decode_all(d, noise));
  line[10] ^= 0x40;
  noise.push_back(0x00);  // ends the noise: one more rejected frame
  EXPECT_FALSE(decode_all(d, noise));
  EXPECT_TRUE(decode_all(d, line));
  EXPECT_EQ(d.rejected(), 2u);
}

TEST(RamStorage, FilesSpanClustersAndFreeTheirSpace) {
  std::vector<std::uint8_t> disk(8 * RamStorage::kClusterSize);
  RamStorage storage(disk);
  EXPECT_EQ(storage.capacity_bytes(), disk.size());
  ASSERT_EQ(storage.create("R0000001.IMR"), Status::kOk);
  EXPECT_EQ(storage.create("R0000002.IMR"), Status::kBusy);  // one file open for writing
  std::vector<std::uint8_t> data(3 * RamStorage::kClusterSize + 100);
  std::iota(data.begin(), data.end(), std::uint8_t{0});
  for (std::size_t at = 0; at < data.size(); at += 512) {
    const std::size_t n = std::min<std::size_t>(512, data.size() - at);
    ASSERT_EQ(storage.append(std::span(data).subspan(at, n)), Status::kOk);
  }
  ASSERT_EQ(storage.close(), Status::kOk);
  EXPECT_EQ(storage.free_bytes(), 4 * RamStorage::kClusterSize);

  // Reads at any offset, across cluster boundaries, short at the end.
  std::vector<std::uint8_t> out(5000);
  std::size_t got = 0;
  ASSERT_EQ(storage.read("R0000001.IMR", 4000, out, got), Status::kOk);
  ASSERT_EQ(got, out.size());
  EXPECT_TRUE(std::equal(out.begin(), out.end(), data.begin() + 4000));
  ASSERT_EQ(storage.read("R0000001.IMR", static_cast<std::uint32_t>(data.size() - 50), out, got),
            Status::kOk);
  EXPECT_EQ(got, 50u);
  std::uint32_t size = 0;
  ASSERT_EQ(storage.file_size("R0000001.IMR", size), Status::kOk);
  EXPECT_EQ(size, data.size());

  fw::hal::FileName name;
  ASSERT_EQ(storage.list(0, name, size), Status::kOk);
  EXPECT_EQ(name.view(), "R0000001.IMR");
  EXPECT_EQ(storage.list(1, name, size), Status::kNotFound);
  EXPECT_EQ(storage.create("R0000001.IMR"), Status::kExists);

  ASSERT_EQ(storage.remove("R0000001.IMR"), Status::kOk);
  EXPECT_EQ(storage.free_bytes(), storage.capacity_bytes());
  EXPECT_EQ(storage.read("R0000001.IMR", 0, out, got), Status::kNotFound);
}

TEST(RamStorage, FullDiskRefusesTheAppend) {
  std::vector<std::uint8_t> disk(2 * RamStorage::kClusterSize);
  RamStorage storage(disk);
  ASSERT_EQ(storage.create("A.IMR"), Status::kOk);
  std::vector<std::uint8_t> block(RamStorage::kClusterSize, 0xAB);
  EXPECT_EQ(storage.append(block), Status::kOk);
  EXPECT_EQ(storage.append(block), Status::kOk);
  EXPECT_EQ(storage.append(std::span(block).first(1)), Status::kNoSpace);
  EXPECT_EQ(storage.free_bytes(), 0u);
}

}  // namespace
}  // namespace imurig::mps2
