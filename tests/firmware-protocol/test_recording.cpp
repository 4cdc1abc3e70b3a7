// Recording file format: writer → bytes → streaming reader round trips, truncation at every byte
// offset, stale and corrupt blocks, dropped samples under a full queue, forward compatibility
// (unknown tags, appended fields), and 64-bit tick extension across the 32-bit wrap.
#include <gtest/gtest.h>

#include <random>
#include <vector>

#include "firmware-protocol/crc32.hpp"
#include "firmware-protocol/crc32c.hpp"
#include "firmware-protocol/recording_reader.hpp"
#include "firmware-protocol/recording_writer.hpp"
#include "tests/firmware-protocol/proto_test_util.hpp"

namespace imurig::fw::rec {
namespace {

using test::MemoryRecording;
using test::sample_header;
using test::sample_imu;

/// Collects everything the reader delivers, in order.
struct Collected final : RecordVisitor {
  std::vector<RecordingHeader> headers;
  std::vector<std::pair<ImuRecord, std::int64_t>> imu;
  std::vector<std::pair<MagRecord, std::int64_t>> mag;
  std::vector<std::pair<TemperatureRecord, std::int64_t>> temperature;
  std::vector<std::pair<MarkerRecord, std::int64_t>> markers;
  std::vector<std::pair<EventRecord, std::int64_t>> events;
  std::vector<std::uint8_t> unknown_tags;

  void on_header(const RecordingHeader& h) override { headers.push_back(h); }
  void on_imu(const ImuRecord& r, std::int64_t t) override { imu.emplace_back(r, t); }
  void on_mag(const MagRecord& r, std::int64_t t) override { mag.emplace_back(r, t); }
  void on_temperature(const TemperatureRecord& r, std::int64_t t) override {
    temperature.emplace_back(r, t);
  }
  void on_marker(const MarkerRecord& r, std::int64_t t) override { markers.emplace_back(r, t); }
  void on_event(const EventRecord& r, std::int64_t t) override { events.emplace_back(r, t); }
  void on_unknown(const RawRecord& r) override { unknown_tags.push_back(r.tag); }
};

/// A recording of `n` IMU samples with the module's mixture of other records: a changed mag
/// sample at 40 Hz reads (2 of 5 IMU periods), temperature every 100 samples, a host-sync marker
/// every 250, ending with finish().
std::vector<std::uint8_t> make_file(std::uint32_t n, std::uint64_t start_us = 5'000'000,
                                    bool close = true) {
  MemoryRecording m;
  const RecordingHeader h = sample_header(start_us);
  EXPECT_TRUE(m.writer().begin(h));
  m.drain();
  const auto t0 = static_cast<std::uint32_t>(start_us);
  for (std::uint32_t k = 0; k < n; ++k) {
    m.add(sample_imu(t0, k));
    if (k % 5 == 1 || k % 5 == 3) {
      m.add(MagRecord{t0 + k * 10'000u + 500u, {static_cast<std::int16_t>(k), 80, -290}});
    }
    if (k % 100 == 0) m.add(TemperatureRecord{t0 + k * 10'000u + 700u, 24});
    if (k % 250 == 0)
      m.add(MarkerRecord{t0 + k * 10'000u + 900u, MarkerKind::kHostSync, k, 1'000'000'000ll * k});
  }
  if (close) m.finish();
  return m.file();
}

TEST(RecordingFormat, RoundTripIsExactAndComplete) {
  MemoryRecording m;
  const RecordingHeader h = sample_header();
  ASSERT_TRUE(m.writer().begin(h));
  std::vector<ImuRecord> imu;
  std::vector<MagRecord> mag;
  for (std::uint32_t k = 0; k < 3000; ++k) {
    imu.push_back(sample_imu(5'000'000, k));
    ASSERT_TRUE(m.add(imu.back()));
    if (k % 3 == 0) {
      mag.push_back({5'000'000 + k * 10'000 + 1, {static_cast<std::int16_t>(-k), 2, 3}});
      ASSERT_TRUE(m.add(mag.back()));
    }
  }
  ASSERT_TRUE(m.add(EventRecord{1, EventKind::kSensorReadError, 3}));
  m.finish();
  const auto& file = m.file();
  ASSERT_EQ(file.size() % kBlockSize, 0u);
  EXPECT_EQ(file.size(), m.writer().stats().file_size);
  EXPECT_EQ(crc32c(file), m.writer().stats().file_crc32c);
  EXPECT_EQ(m.writer().stats().imu_records, 3000u);
  EXPECT_EQ(m.writer().stats().mag_records, 1000u);

  Collected c;
  const ReadReport r = read_recording(file, c);
  EXPECT_TRUE(r.complete());
  EXPECT_EQ(r.file, FileStatus::kOk);
  EXPECT_EQ(r.blocks, file.size() / kBlockSize);
  EXPECT_EQ(r.blocks_ok, r.blocks);
  ASSERT_EQ(c.headers.size(), 1u);
  EXPECT_EQ(c.headers[0], h);
  ASSERT_EQ(c.imu.size(), imu.size());
  for (std::size_t i = 0; i < imu.size(); ++i) {
    EXPECT_EQ(c.imu[i].first, imu[i]);
    EXPECT_EQ(c.imu[i].second, 5'000'000 + static_cast<std::int64_t>(i) * 10'000);
  }
  ASSERT_EQ(c.mag.size(), mag.size());
  for (std::size_t i = 0; i < mag.size(); ++i) EXPECT_EQ(c.mag[i].first, mag[i]);
  EXPECT_EQ(r.sensor_read_errors, 3u);
}

TEST(RecordingFormat, AnySplitOfTheInputGivesTheSameResult) {
  const auto file = make_file(900);
  Collected whole;
  const ReadReport rw = read_recording(file, whole);
  std::mt19937_64 rng(31);
  for (int trial = 0; trial < 10; ++trial) {
    Collected parts;
    RecordingReader reader(parts);
    for (std::size_t pos = 0; pos < file.size();) {
      const std::size_t n = std::min<std::size_t>(1 + rng() % 1500, file.size() - pos);
      reader.feed(std::span(file).subspan(pos, n));
      pos += n;
    }
    const ReadReport rp = reader.finish();
    EXPECT_EQ(rp.imu_records, rw.imu_records);
    EXPECT_EQ(parts.imu, whole.imu);
    EXPECT_EQ(parts.mag, whole.mag);
    EXPECT_EQ(parts.markers, whole.markers);
    EXPECT_TRUE(rp.complete());
  }
}

/// Records per block counted independently of the reader (parse_block + RecordCursor).
std::vector<std::uint32_t> imu_per_block(const std::vector<std::uint8_t>& file) {
  std::vector<std::uint32_t> counts;
  for (std::size_t b = 0; b + kBlockSize <= file.size(); b += kBlockSize) {
    BlockInfo info;
    const ConstBlockSpan block(file.data() + b, kBlockSize);
    EXPECT_EQ(parse_block(block, info), BlockStatus::kOk);
    std::uint32_t n = 0;
    if (b > 0) {
      RecordCursor cursor(block_data(block, info));
      RawRecord raw;
      while (cursor.next(raw) == RecordCursor::Status::kRecord) {
        n += raw.tag == static_cast<std::uint8_t>(RecordTag::kImu);
      }
    }
    counts.push_back(n);
  }
  return counts;
}

TEST(RecordingFormat, TruncationAtEveryByteDecodesTheCompleteBlocksAndReportsTheLoss) {
  const auto file = make_file(120);  // 1 header + 6 data blocks
  ASSERT_GE(file.size(), 5 * kBlockSize);
  const auto per_block = imu_per_block(file);
  Collected full;
  read_recording(file, full);

  for (std::size_t cut = 0; cut <= file.size(); ++cut) {
    Collected c;
    const ReadReport r = read_recording(std::span(file).first(cut), c);
    const std::size_t blocks = cut / kBlockSize;
    ASSERT_EQ(r.blocks, blocks) << cut;
    ASSERT_EQ(r.trailing_bytes, cut % kBlockSize) << cut;
    ASSERT_EQ(r.blocks_bad, 0u) << cut;
    if (blocks == 0) {
      ASSERT_EQ(r.file, FileStatus::kNoHeader);
      ASSERT_TRUE(c.headers.empty());
      continue;
    }
    ASSERT_EQ(r.file, FileStatus::kOk);
    std::uint32_t expected = 0;
    for (std::size_t b = 0; b < blocks; ++b) expected += per_block[b];
    ASSERT_EQ(c.imu.size(), expected) << cut;
    // What decodes is exactly the prefix of the full recording: nothing is garbage.
    ASSERT_TRUE(std::equal(c.imu.begin(), c.imu.end(), full.imu.begin())) << cut;
    ASSERT_EQ(r.closed, cut == file.size()) << cut;
    ASSERT_EQ(r.complete(), cut == file.size()) << cut;
  }
}

TEST(RecordingFormat, PowerLossWithoutFinishIsReportedAsNotClosed) {
  const auto file = make_file(500, 5'000'000, /*close=*/false);
  Collected c;
  const ReadReport r = read_recording(file, c);
  EXPECT_EQ(r.file, FileStatus::kOk);
  EXPECT_FALSE(r.closed);
  EXPECT_FALSE(r.complete());
  EXPECT_EQ(r.blocks_bad, 0u);
  EXPECT_GT(c.imu.size(), 400u);  // all but the records of the unsealed last block
}

std::vector<std::uint8_t> block_at(const std::vector<std::uint8_t>& file, std::size_t index) {
  return {file.begin() + static_cast<std::ptrdiff_t>(index * kBlockSize),
          file.begin() + static_cast<std::ptrdiff_t>((index + 1) * kBlockSize)};
}

TEST(RecordingFormat, StaleSectorsAfterTheEndAreNotDecoded) {
  const auto base = make_file(200, 5'000'000, /*close=*/false);
  const std::size_t n = base.size() / kBlockSize;
  Collected reference;
  const ReadReport r0 = read_recording(base, reference);

  // (a) a sector of an older recording that happens to sit at the right position and sequence;
  MemoryRecording other;
  RecordingHeader h = sample_header();
  h.recording_id = 0x0BADF00D;
  ASSERT_TRUE(other.writer().begin(h));
  for (std::uint32_t k = 0; k < 400; ++k) other.add(sample_imu(1, k));
  other.finish();
  ASSERT_GT(other.file().size(), base.size());
  // (b) a block of this recording repeated (wrong sequence); (c) an erased sector.
  const std::vector<std::vector<std::uint8_t>> tails = {
      block_at(other.file(), n), block_at(base, 2), std::vector<std::uint8_t>(kBlockSize, 0xFF)};
  const BlockProblem problems[] = {BlockProblem::kBadRecordingId, BlockProblem::kBadSequence,
                                   BlockProblem::kBadMagic};
  for (std::size_t i = 0; i < tails.size(); ++i) {
    auto file = base;
    file.insert(file.end(), tails[i].begin(), tails[i].end());
    Collected c;
    const ReadReport r = read_recording(file, c);
    EXPECT_EQ(r.blocks_bad, 1u);
    EXPECT_EQ(r.first_bad_block, n);
    EXPECT_EQ(r.first_problem, problems[i]);
    EXPECT_EQ(c.imu, reference.imu);
    EXPECT_EQ(r.imu_records, r0.imu_records);
  }
}

TEST(RecordingFormat, BlocksAfterTheFinalBlockAreRejected) {
  auto file = make_file(100);
  const std::size_t n = file.size() / kBlockSize;
  auto extra = block_at(file, 1);
  BlockInfo info;
  ASSERT_EQ(parse_block(ConstBlockSpan(extra.data(), kBlockSize), info), BlockStatus::kOk);
  info.sequence = static_cast<std::uint32_t>(n);  // right id and position: only "after final"
  seal_block(BlockSpan(extra.data(), kBlockSize), info);
  file.insert(file.end(), extra.begin(), extra.end());
  Collected c;
  const ReadReport r = read_recording(file, c);
  EXPECT_TRUE(r.closed);
  EXPECT_EQ(r.blocks_bad, 1u);
  EXPECT_EQ(r.first_bad_block, n);
  EXPECT_EQ(r.first_problem, BlockProblem::kAfterFinal);
  EXPECT_EQ(c.imu.size(), 100u);
  EXPECT_FALSE(r.complete());
}

TEST(RecordingFormat, ACorruptBlockIsSkippedAndTheRestStillDecodes) {
  auto file = make_file(300);
  const auto per_block = imu_per_block(file);
  file[3 * kBlockSize + 100] ^= 0x04;
  Collected c;
  const ReadReport r = read_recording(file, c);
  EXPECT_EQ(r.blocks_bad, 1u);
  EXPECT_EQ(r.first_bad_block, 3u);
  EXPECT_EQ(r.first_problem, BlockProblem::kBadCrc);
  EXPECT_TRUE(r.closed);
  EXPECT_FALSE(r.complete());
  EXPECT_EQ(c.imu.size(), 300u - per_block[3]);
  for (std::size_t i = 1; i < c.imu.size(); ++i) EXPECT_GT(c.imu[i].second, c.imu[i - 1].second);
}

TEST(RecordingFormat, HeaderProblemsStopDecoding) {
  auto file = make_file(50);
  {
    auto bad = file;
    bad[40] ^= 0x01;  // inside the header block
    Collected c;
    const ReadReport r = read_recording(bad, c);
    EXPECT_EQ(r.file, FileStatus::kBadHeaderBlock);
    EXPECT_EQ(r.first_problem, BlockProblem::kBadCrc);
    EXPECT_EQ(r.blocks_bad, r.blocks);
    EXPECT_TRUE(c.imu.empty());
  }
  {
    // A newer, incompatible format version (valid block, valid CRC).
    auto bad = file;
    BlockInfo info;
    ASSERT_EQ(parse_block(ConstBlockSpan(bad.data(), kBlockSize), info), BlockStatus::kOk);
    bad[kBlockHeaderSize] = 2;  // format_version low byte
    seal_block(BlockSpan(bad.data(), kBlockSize), info);
    Collected c;
    const ReadReport r = read_recording(bad, c);
    EXPECT_EQ(r.file, FileStatus::kUnsupportedVersion);
    EXPECT_TRUE(c.imu.empty());
    EXPECT_TRUE(c.headers.empty());
  }
  {
    Collected c;
    const ReadReport r = read_recording(std::span(file).first(300), c);
    EXPECT_EQ(r.file, FileStatus::kNoHeader);
    EXPECT_EQ(r.trailing_bytes, 300u);
  }
}

TEST(RecordingFormat, UnknownTagsAndAppendedFieldsAreSkippedByOldReaders) {
  std::vector<std::uint8_t> file;
  {
    MemoryRecording m;
    ASSERT_TRUE(m.writer().begin(sample_header()));
    m.drain();
    file = m.file();
  }
  std::vector<std::uint8_t> block(kBlockSize);
  std::size_t used = kBlockHeaderSize;
  auto put = [&](std::initializer_list<std::uint8_t> bytes) {
    for (std::uint8_t b : bytes) block[used++] = b;
  };
  put({0x06, 7, 1, 2, 3, 4, 5, 6, 7});  // a future pressure record
  // An IMU record with 4 appended bytes (a future field).
  put({0x01, 20, 0x10, 0x27, 0, 0, 1, 0, 2, 0, 3, 0, 4, 0, 5, 0, 6, 0, 0xEE, 0xEE, 0xEE, 0xEE});
  put({0x02, 3, 0, 0, 0});  // a mag record too short for its fields: malformed, skipped
  put({0x03, 5, 0x20, 0x4E, 0, 0, 25});
  put({0x01, 40, 1, 2});  // runs past the data: the rest of the block is unusable
  seal_block(BlockSpan(block.data(), kBlockSize),
             {1, 0x5EEDBEEF, static_cast<std::uint16_t>(used - kBlockHeaderSize), kBlockFlagFinal});
  file.insert(file.end(), block.begin(), block.end());

  Collected c;
  const ReadReport r = read_recording(file, c);
  EXPECT_EQ(r.file, FileStatus::kOk);
  EXPECT_TRUE(r.closed);
  EXPECT_EQ(r.unknown_records, 1u);
  ASSERT_EQ(c.unknown_tags.size(), 1u);
  EXPECT_EQ(c.unknown_tags[0], 0x06);
  ASSERT_EQ(c.imu.size(), 1u);
  EXPECT_EQ(c.imu[0].first.tick, 10'000u);
  EXPECT_EQ(c.imu[0].first.gyr, (Triad{1, 2, 3}));
  EXPECT_EQ(c.imu[0].first.acc, (Triad{4, 5, 6}));
  ASSERT_EQ(c.temperature.size(), 1u);
  EXPECT_EQ(c.temperature[0].first.counts, 25);
  EXPECT_EQ(r.malformed_records, 2u);
}

TEST(RecordingFormat, TicksAreExtendedMonotonicAcrossThe32BitWrap) {
  // Start 10 s before the wrap of the 32-bit µs tick, on the third epoch of the 64-bit clock.
  const std::uint64_t start = 3 * (1ull << 32) - 10'000'000;
  const auto file = make_file(2500, start);  // 25 s: crosses the wrap
  Collected c;
  const ReadReport r = read_recording(file, c);
  ASSERT_TRUE(r.complete());
  ASSERT_EQ(c.imu.size(), 2500u);
  EXPECT_GT(c.imu.front().first.tick, c.imu.back().first.tick);  // the raw ticks did wrap
  for (std::size_t i = 0; i < c.imu.size(); ++i) {
    ASSERT_EQ(c.imu[i].second,
              static_cast<std::int64_t>(start) + static_cast<std::int64_t>(i) * 10'000)
        << i;
  }
  for (std::size_t i = 1; i < c.mag.size(); ++i) ASSERT_GT(c.mag[i].second, c.mag[i - 1].second);
}

TEST(RecordingWriter, DropsWhenStorageLagsAndReportsTheGap) {
  std::vector<std::uint8_t> pool(3 * kBlockSize);
  RecordingWriter w(pool);
  ASSERT_TRUE(w.begin(sample_header()));
  std::vector<std::uint8_t> file;
  auto drain = [&] {
    for (auto b = w.front_block(); !b.empty(); b = w.front_block()) {
      EXPECT_EQ(w.front_offset(), file.size());
      file.insert(file.end(), b.begin(), b.end());
      w.pop_block();
    }
  };
  // Storage stalls (an SD write spike): nothing is drained while 200 samples arrive.
  std::uint32_t accepted = 0;
  for (std::uint32_t k = 0; k < 200; ++k) accepted += w.add(sample_imu(0, k));
  EXPECT_LT(accepted, 200u);
  EXPECT_EQ(w.stats().dropped_imu, 200u - accepted);
  EXPECT_EQ(w.queued_blocks(), w.capacity_blocks());
  drain();
  for (std::uint32_t k = 200; k < 300; ++k) {
    EXPECT_TRUE(w.add(sample_imu(0, k)));
    drain();
  }
  while (!w.finish()) drain();
  drain();
  EXPECT_FALSE(w.add(sample_imu(0, 999)));  // closed

  Collected c;
  const ReadReport r = read_recording(file, c);
  EXPECT_TRUE(r.complete());
  EXPECT_EQ(c.imu.size(), accepted + 100u);
  EXPECT_EQ(r.dropped_imu_samples, 200u - accepted);
  ASSERT_EQ(c.events.size(), 1u);
  EXPECT_EQ(c.events[0].first.kind, EventKind::kImuSamplesDropped);
  EXPECT_EQ(c.events[0].first.tick, 200u * 10'000u);  // stamped at the first sample after the gap
  EXPECT_EQ(crc32c(file), w.stats().file_crc32c);
}

TEST(RecordingWriter, FinishWaitsForAFreeSlotAndFlushSealsPartialBlocks) {
  std::vector<std::uint8_t> pool(2 * kBlockSize);
  RecordingWriter w(pool);
  EXPECT_FALSE(w.finish());  // nothing begun
  ASSERT_TRUE(w.begin(sample_header()));
  ASSERT_TRUE(w.add(sample_imu(0, 0)));
  w.flush();
  EXPECT_EQ(w.queued_blocks(), 2u);  // header + one partial block
  EXPECT_FALSE(w.finish());          // both slots hold unwritten blocks
  EXPECT_FALSE(w.active());
  w.pop_block();
  EXPECT_TRUE(w.finish());
  EXPECT_TRUE(w.closed());
  EXPECT_EQ(w.stats().blocks_sealed, 3u);
  EXPECT_FALSE(
      RecordingWriter(std::span<std::uint8_t>(pool).first(kBlockSize)).begin(sample_header()));
  RecordingHeader bad = sample_header();
  bad.name = {};
  EXPECT_FALSE(w.begin(bad));
}

TEST(RecordingFormat, HeaderRoundTripsAndRejectsBadFields) {
  RecordingHeader h = sample_header(0xFFFF'FFFF'FFFFull);
  h.config.unit_sel = kUnitSelGyrRps;
  std::array<std::uint8_t, kBlockDataSize> buf{};
  const std::size_t n = encode_header(h, buf);
  ASSERT_EQ(n, kHeaderFixedSize + 1 + h.name.size());
  RecordingHeader back;
  ASSERT_EQ(decode_header(std::span(buf).first(n), back), HeaderStatus::kOk);
  EXPECT_EQ(back, h);
  // Appended fields of a later version are ignored.
  EXPECT_EQ(decode_header(std::span(buf).first(n + 10), back), HeaderStatus::kOk);
  for (std::size_t cut = 0; cut < n; ++cut) {
    EXPECT_EQ(decode_header(std::span(buf).first(cut), back), HeaderStatus::kTruncated) << cut;
  }
  h.config.imu_period_us = 0;
  EXPECT_EQ(encode_header(h, buf), 0u);
}

}  // namespace
}  // namespace imurig::fw::rec
