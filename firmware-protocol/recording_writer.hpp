// Builds a recording file block by block in a caller-provided pool of 512-byte block slots
// (recording_format.hpp, PROTOCOL.md §7). The sampling side adds records; the storage side takes
// sealed blocks in file order and writes them to the card. When every slot holds an unwritten
// block (an SD write spike), new records are dropped and counted, and an event record reports the
// gap as soon as there is room again: the sampling schedule never waits for storage.
//
// Concurrency: one producer context (begin/add/flush/finish/stats) and one consumer context
// (front_block/front_offset/pop_block) may run concurrently — e.g. a timer interrupt adding samples
// while the main loop writes blocks — because they share only two atomic counters. begin() must not
// run while the consumer is busy with a block. No heap; freestanding.
#pragma once

#include <atomic>
#include <cstddef>
#include <cstdint>
#include <span>

#include "firmware-protocol/recording_format.hpp"

namespace imurig::fw::rec {

struct WriterStats {
  std::uint32_t imu_records = 0;  // written into blocks (sealed or open)
  std::uint32_t mag_records = 0;
  std::uint32_t temperature_records = 0;
  std::uint32_t marker_records = 0;
  std::uint32_t event_records = 0;
  std::uint32_t dropped_imu = 0;  // refused: no free block slot (or not recording)
  std::uint32_t dropped_mag = 0;
  std::uint32_t dropped_other = 0;
  std::uint32_t blocks_sealed = 0;  // including the header block
  std::uint32_t file_size = 0;      // bytes of sealed blocks
  std::uint32_t file_crc32c = 0;    // CRC-32C of the sealed blocks, in file order (§3.10)
};

class RecordingWriter {
 public:
  /// `pool` holds the block slots: at least 2 × kBlockSize bytes (size / kBlockSize slots);
  /// it must outlive the writer.
  explicit RecordingWriter(std::span<std::uint8_t> pool);

  RecordingWriter(const RecordingWriter&) = delete;
  RecordingWriter& operator=(const RecordingWriter&) = delete;

  /// Starts a recording: discards any state of a previous one and queues block 0 (the header).
  /// False if the header is invalid (encode_header refused it) or the pool is too small.
  bool begin(const RecordingHeader& header);

  /// Appends a record to the open block, sealing it and opening the next when full. False if the
  /// record was dropped (no recording active, or no free slot); drops are counted.
  bool add(const ImuRecord& record);
  bool add(const MagRecord& record);
  bool add(const TemperatureRecord& record);
  bool add(const MarkerRecord& record);
  bool add(const EventRecord& record);

  /// Seals the open block if it holds records (bounds what a power loss can take; wastes the rest
  /// of the block).
  void flush();

  /// Ends the recording: further adds are refused, and the open block (or, if every slot was
  /// sealed, a new empty block) is sealed with kBlockFlagFinal. Returns true once the final block
  /// is sealed; false if no slot was free — call again after the storage side popped a block.
  bool finish();

  bool active() const { return active_; }  // between begin() and finish()
  bool closed() const { return closed_; }  // the final block is sealed

  // ---- storage side ----
  /// The oldest sealed block not yet written (kBlockSize bytes), or an empty span.
  std::span<const std::uint8_t> front_block() const;
  /// Its byte offset in the file.
  std::uint32_t front_offset() const;
  /// The front block has been written.
  void pop_block();
  std::size_t queued_blocks() const;
  std::size_t capacity_blocks() const { return slots_; }
  std::uint32_t blocks_written() const { return written_.load(std::memory_order_acquire); }

  const WriterStats& stats() const { return stats_; }
  const RecordingHeader& header() const { return header_; }

 private:
  BlockSpan slot(std::uint32_t sequence) const;
  bool try_open();
  void seal_open(std::uint16_t flags);
  bool append(std::span<const std::uint8_t> record);
  void emit_pending_drops(std::uint32_t tick);
  template <class R>
  bool add_record(const R& record, std::uint32_t& written, std::uint32_t& dropped);

  std::span<std::uint8_t> pool_;
  std::size_t slots_ = 0;
  RecordingHeader header_{};
  WriterStats stats_{};
  std::atomic<std::uint32_t> sealed_{0};   // blocks sealed (producer writes)
  std::atomic<std::uint32_t> written_{0};  // blocks written (consumer writes)
  std::size_t used_ = 0;                   // data bytes in the open block
  std::uint32_t pending_dropped_imu_ = 0;  // not yet reported by an event record
  std::uint32_t pending_dropped_mag_ = 0;
  std::uint32_t last_tick_ = 0;  // of the last record added (stamps the closing drop event)
  bool open_ = false;
  bool active_ = false;
  bool finishing_ = false;
  bool closed_ = false;
};

}  // namespace imurig::fw::rec
