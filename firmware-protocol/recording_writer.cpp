#include "firmware-protocol/recording_writer.hpp"

#include <array>

#include "firmware-protocol/crc32.hpp"
#include "firmware-protocol/crc32c.hpp"

namespace imurig::fw::rec {

RecordingWriter::RecordingWriter(std::span<std::uint8_t> pool)
    : pool_(pool), slots_(pool.size() / kBlockSize) {}

BlockSpan RecordingWriter::slot(std::uint32_t sequence) const {
  return BlockSpan(pool_.data() + (sequence % slots_) * kBlockSize, kBlockSize);
}

std::size_t RecordingWriter::queued_blocks() const {
  return sealed_.load(std::memory_order_acquire) - written_.load(std::memory_order_acquire);
}

bool RecordingWriter::begin(const RecordingHeader& header) {
  active_ = false;
  finishing_ = false;
  closed_ = false;
  open_ = false;
  last_tick_ = 0;
  if (slots_ < 2) return false;
  sealed_.store(0, std::memory_order_relaxed);
  written_.store(0, std::memory_order_release);
  stats_ = WriterStats{};
  pending_dropped_imu_ = 0;
  pending_dropped_mag_ = 0;
  BlockSpan block = slot(0);
  const std::size_t n = encode_header(
      header, std::span<std::uint8_t>(block).subspan(kBlockHeaderSize, kBlockDataSize));
  if (n == 0) return false;
  header_ = header;
  open_ = true;
  used_ = n;
  seal_open(kBlockFlagHeader);
  active_ = true;
  return true;
}

bool RecordingWriter::try_open() {
  if (open_) return true;
  const std::uint32_t sealed = sealed_.load(std::memory_order_relaxed);
  if (sealed - written_.load(std::memory_order_acquire) >= slots_) return false;
  open_ = true;
  used_ = 0;
  return true;
}

void RecordingWriter::seal_open(std::uint16_t flags) {
  const std::uint32_t sequence = sealed_.load(std::memory_order_relaxed);
  BlockSpan block = slot(sequence);
  BlockInfo info;
  info.sequence = sequence;
  info.recording_id = header_.recording_id;
  info.data_length = static_cast<std::uint16_t>(used_);
  info.flags = flags;
  seal_block(block, info);
  stats_.file_crc32c = crc32c(block, stats_.file_crc32c);
  stats_.blocks_sealed = sequence + 1;
  stats_.file_size = stats_.blocks_sealed * static_cast<std::uint32_t>(kBlockSize);
  open_ = false;
  used_ = 0;
  sealed_.store(sequence + 1, std::memory_order_release);  // publishes the block to the consumer
}

bool RecordingWriter::append(std::span<const std::uint8_t> record) {
  if (!try_open()) return false;
  if (used_ + record.size() > kBlockDataSize) {
    seal_open(0);
    if (!try_open()) return false;
  }
  BlockSpan block = slot(sealed_.load(std::memory_order_relaxed));
  for (std::size_t i = 0; i < record.size(); ++i) block[kBlockHeaderSize + used_ + i] = record[i];
  used_ += record.size();
  return true;
}

void RecordingWriter::emit_pending_drops(std::uint32_t tick) {
  std::array<std::uint8_t, kRecordHeaderSize + kEventPayloadSize> bytes{};
  if (pending_dropped_imu_ > 0) {
    const EventRecord e{tick, EventKind::kImuSamplesDropped, pending_dropped_imu_};
    if (!append(std::span(bytes).first(encode_record(e, bytes)))) return;
    ++stats_.event_records;
    pending_dropped_imu_ = 0;
  }
  if (pending_dropped_mag_ > 0) {
    const EventRecord e{tick, EventKind::kMagSamplesDropped, pending_dropped_mag_};
    if (!append(std::span(bytes).first(encode_record(e, bytes)))) return;
    ++stats_.event_records;
    pending_dropped_mag_ = 0;
  }
}

template <class R>
bool RecordingWriter::add_record(const R& record, std::uint32_t& written, std::uint32_t& dropped) {
  if (!active_) {
    ++dropped;
    return false;
  }
  if (pending_dropped_imu_ > 0 || pending_dropped_mag_ > 0) emit_pending_drops(record.tick);
  std::array<std::uint8_t, kRecordHeaderSize + kMarkerPayloadSize> bytes{};  // largest record
  const std::size_t n = encode_record(record, bytes);
  if (!append(std::span(bytes).first(n))) {
    ++dropped;
    return false;
  }
  ++written;
  last_tick_ = record.tick;
  return true;
}

bool RecordingWriter::add(const ImuRecord& r) {
  const bool ok = add_record(r, stats_.imu_records, stats_.dropped_imu);
  if (!ok && active_) ++pending_dropped_imu_;
  return ok;
}

bool RecordingWriter::add(const MagRecord& r) {
  const bool ok = add_record(r, stats_.mag_records, stats_.dropped_mag);
  if (!ok && active_) ++pending_dropped_mag_;
  return ok;
}

bool RecordingWriter::add(const TemperatureRecord& r) {
  return add_record(r, stats_.temperature_records, stats_.dropped_other);
}

bool RecordingWriter::add(const MarkerRecord& r) {
  return add_record(r, stats_.marker_records, stats_.dropped_other);
}

bool RecordingWriter::add(const EventRecord& r) {
  return add_record(r, stats_.event_records, stats_.dropped_other);
}

void RecordingWriter::flush() {
  if (active_ && open_ && used_ > 0) seal_open(0);
}

bool RecordingWriter::finish() {
  if (closed_) return true;
  if (!active_ && !finishing_) return false;  // no recording begun
  active_ = false;
  finishing_ = true;
  // Report a gap that no later record revealed, stamped like the last record added.
  if (pending_dropped_imu_ > 0 || pending_dropped_mag_ > 0) emit_pending_drops(last_tick_);
  if (!try_open()) return false;
  seal_open(kBlockFlagFinal);
  closed_ = true;
  finishing_ = false;
  return true;
}

std::span<const std::uint8_t> RecordingWriter::front_block() const {
  const std::uint32_t written = written_.load(std::memory_order_relaxed);
  if (sealed_.load(std::memory_order_acquire) == written) return {};
  return slot(written);
}

std::uint32_t RecordingWriter::front_offset() const {
  return written_.load(std::memory_order_relaxed) * static_cast<std::uint32_t>(kBlockSize);
}

void RecordingWriter::pop_block() {
  const std::uint32_t written = written_.load(std::memory_order_relaxed);
  if (sealed_.load(std::memory_order_acquire) == written) return;
  written_.store(written + 1, std::memory_order_release);
}

}  // namespace imurig::fw::rec
