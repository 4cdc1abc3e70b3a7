// Streaming reader of recording files (recording_format.hpp, PROTOCOL.md §7.5): bytes in any
// split, records out through a visitor with their ticks extended to 64-bit module µs. Blocks
// that fail a check (magic, CRC, length, sequence = position, recording id, or coming after the
// final block) are skipped and counted; a file cut mid-block (power loss) is reported, never
// decoded as garbage. Used by the host decoder (rig/module/recording_decoder), by the fuzz
// target, and by firmware that rebuilds its listing after a reset. Freestanding.
#pragma once

#include <array>
#include <cstddef>
#include <cstdint>
#include <span>

#include "firmware-protocol/recording_format.hpp"
#include "firmware-protocol/tick_extender.hpp"

namespace imurig::fw::rec {

/// Receives the decoded content in file order. t_us: the record's tick extended to 64-bit module
/// time (µs). Defaults ignore everything.
class RecordVisitor {
 public:
  virtual void on_header(const RecordingHeader& /*header*/) {}
  virtual void on_imu(const ImuRecord& /*r*/, std::int64_t /*t_us*/) {}
  virtual void on_mag(const MagRecord& /*r*/, std::int64_t /*t_us*/) {}
  virtual void on_temperature(const TemperatureRecord& /*r*/, std::int64_t /*t_us*/) {}
  virtual void on_marker(const MarkerRecord& /*r*/, std::int64_t /*t_us*/) {}
  virtual void on_event(const EventRecord& /*r*/, std::int64_t /*t_us*/) {}
  /// A record with a tag this reader does not know (skipped by design: newer sensors).
  virtual void on_unknown(const RawRecord& /*r*/) {}

 protected:
  // Non-virtual and protected: no deleting destructor, so no operator delete on the Due.
  ~RecordVisitor() = default;
};

enum class FileStatus : std::uint8_t {
  kOk = 0,              // header decoded
  kNoHeader,            // not even one complete block
  kBadHeaderBlock,      // block 0 fails its checks or is not a header block
  kUnsupportedVersion,  // format_version this reader does not know
  kBadHeader,           // header fields invalid
};

inline constexpr std::uint32_t kNoBlock = 0xFFFFFFFFu;

enum class BlockProblem : std::uint8_t {
  kNone = 0,
  kBadMagic,
  kBadCrc,
  kBadLength,
  kBadSequence,     // sequence ≠ block index (stale sector)
  kBadRecordingId,  // from another recording (stale sector)
  kAfterFinal,      // a valid-looking block after the final one
  kNoHeader,        // the header did not decode, so nothing after it is trusted
};

struct ReadReport {
  FileStatus file = FileStatus::kNoHeader;
  std::uint32_t blocks = 0;      // complete blocks seen, header block included
  std::uint32_t blocks_ok = 0;   // decoded
  std::uint32_t blocks_bad = 0;  // skipped (see first_bad_block / first_problem)
  std::uint32_t first_bad_block = kNoBlock;
  BlockProblem first_problem = BlockProblem::kNone;
  std::uint32_t trailing_bytes = 0;  // an incomplete last block (power loss mid-write), ignored
  bool closed = false;               // the final block was seen: the recording was stopped
  std::uint32_t imu_records = 0;
  std::uint32_t mag_records = 0;
  std::uint32_t temperature_records = 0;
  std::uint32_t marker_records = 0;
  std::uint32_t event_records = 0;
  std::uint32_t unknown_records = 0;      // skipped: tags this reader does not know
  std::uint32_t malformed_records = 0;    // known tag with a short payload, or a record running
                                          // past its block's data (rest of that block skipped)
  std::uint64_t dropped_imu_samples = 0;  // sums of the event records
  std::uint64_t dropped_mag_samples = 0;
  std::uint64_t sensor_read_errors = 0;

  /// Everything the module wrote arrived and decoded, and the recording was closed.
  bool complete() const {
    return file == FileStatus::kOk && blocks_bad == 0 && trailing_bytes == 0 && closed &&
           malformed_records == 0;
  }
};

class RecordingReader {
 public:
  explicit RecordingReader(RecordVisitor& visitor);

  RecordingReader(const RecordingReader&) = delete;
  RecordingReader& operator=(const RecordingReader&) = delete;

  /// Feeds the next bytes of the file (any split).
  void feed(std::span<const std::uint8_t> bytes);
  /// End of file: accounts for an incomplete last block. Returns the final report.
  const ReadReport& finish();

  const ReadReport& report() const { return report_; }
  /// Valid once report().file == FileStatus::kOk.
  const RecordingHeader& header() const { return header_; }

 private:
  void process_block(ConstBlockSpan block);
  void bad_block(BlockProblem problem);
  void decode_records(std::span<const std::uint8_t> data);

  RecordVisitor& visitor_;
  std::array<std::uint8_t, kBlockSize> partial_{};
  std::size_t partial_size_ = 0;
  std::uint32_t index_ = 0;  // index of the next complete block
  RecordingHeader header_{};
  TickExtender ticks_{};
  ReadReport report_{};
};

/// Reads a whole file held in memory.
ReadReport read_recording(std::span<const std::uint8_t> file, RecordVisitor& visitor);

}  // namespace imurig::fw::rec
