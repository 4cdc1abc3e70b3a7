#include "firmware-protocol/recording_reader.hpp"

namespace imurig::fw::rec {

RecordingReader::RecordingReader(RecordVisitor& visitor) : visitor_(visitor) {}

void RecordingReader::feed(std::span<const std::uint8_t> bytes) {
  std::size_t i = 0;
  if (partial_size_ > 0) {
    while (i < bytes.size() && partial_size_ < kBlockSize) partial_[partial_size_++] = bytes[i++];
    if (partial_size_ < kBlockSize) return;
    process_block(partial_);
    partial_size_ = 0;
  }
  while (bytes.size() - i >= kBlockSize) {  // whole blocks straight from the input
    process_block(ConstBlockSpan(bytes.data() + i, kBlockSize));
    i += kBlockSize;
  }
  while (i < bytes.size()) partial_[partial_size_++] = bytes[i++];
}

const ReadReport& RecordingReader::finish() {
  report_.trailing_bytes = static_cast<std::uint32_t>(partial_size_);
  return report_;
}

void RecordingReader::bad_block(BlockProblem problem) {
  ++report_.blocks_bad;
  if (report_.first_bad_block == kNoBlock) {
    report_.first_bad_block = index_;
    report_.first_problem = problem;
  }
}

void RecordingReader::process_block(ConstBlockSpan block) {
  ++report_.blocks;
  BlockInfo info;
  const BlockStatus status = parse_block(block, info);
  BlockProblem problem = BlockProblem::kNone;
  switch (status) {
    case BlockStatus::kOk:
      break;
    case BlockStatus::kBadMagic:
      problem = BlockProblem::kBadMagic;
      break;
    case BlockStatus::kBadCrc:
      problem = BlockProblem::kBadCrc;
      break;
    case BlockStatus::kBadLength:
      problem = BlockProblem::kBadLength;
      break;
  }
  if (problem == BlockProblem::kNone && info.sequence != index_)
    problem = BlockProblem::kBadSequence;

  if (index_ == 0) {
    if (problem == BlockProblem::kNone && (info.flags & kBlockFlagHeader) == 0) {
      problem = BlockProblem::kBadSequence;
    }
    if (problem != BlockProblem::kNone) {
      report_.file = FileStatus::kBadHeaderBlock;
      bad_block(problem);
    } else {
      switch (decode_header(block_data(block, info), header_)) {
        case HeaderStatus::kOk:
          report_.file =
              header_.recording_id == info.recording_id ? FileStatus::kOk : FileStatus::kBadHeader;
          break;
        case HeaderStatus::kUnsupportedVersion:
          report_.file = FileStatus::kUnsupportedVersion;
          break;
        case HeaderStatus::kTruncated:
        case HeaderStatus::kInvalidValue:
          report_.file = FileStatus::kBadHeader;
          break;
      }
      if (report_.file == FileStatus::kOk) {
        ++report_.blocks_ok;
        ticks_ = TickExtender(static_cast<std::int64_t>(header_.start_time_us));
        visitor_.on_header(header_);
        if ((info.flags & kBlockFlagFinal) != 0) report_.closed = true;
      } else {
        bad_block(BlockProblem::kNoHeader);
      }
    }
    ++index_;
    return;
  }

  if (report_.file != FileStatus::kOk) {
    problem = BlockProblem::kNoHeader;
  } else if (problem == BlockProblem::kNone) {
    if (info.recording_id != header_.recording_id) {
      problem = BlockProblem::kBadRecordingId;
    } else if (report_.closed) {
      problem = BlockProblem::kAfterFinal;
    } else if ((info.flags & kBlockFlagHeader) != 0) {
      problem = BlockProblem::kBadSequence;  // a second header block
    }
  }
  if (problem != BlockProblem::kNone) {
    bad_block(problem);
  } else {
    ++report_.blocks_ok;
    decode_records(block_data(block, info));
    if ((info.flags & kBlockFlagFinal) != 0) report_.closed = true;
  }
  ++index_;
}

void RecordingReader::decode_records(std::span<const std::uint8_t> data) {
  RecordCursor cursor(data);
  RawRecord raw;
  for (;;) {
    const RecordCursor::Status s = cursor.next(raw);
    if (s == RecordCursor::Status::kEnd) return;
    if (s == RecordCursor::Status::kMalformed) {
      ++report_.malformed_records;
      return;
    }
    bool ok = true;
    switch (static_cast<RecordTag>(raw.tag)) {
      case RecordTag::kImu: {
        ImuRecord r;
        ok = decode_record(raw, r);
        if (ok) {
          ++report_.imu_records;
          visitor_.on_imu(r, ticks_.extend(r.tick));
        }
        break;
      }
      case RecordTag::kMag: {
        MagRecord r;
        ok = decode_record(raw, r);
        if (ok) {
          ++report_.mag_records;
          visitor_.on_mag(r, ticks_.extend(r.tick));
        }
        break;
      }
      case RecordTag::kTemperature: {
        TemperatureRecord r;
        ok = decode_record(raw, r);
        if (ok) {
          ++report_.temperature_records;
          visitor_.on_temperature(r, ticks_.extend(r.tick));
        }
        break;
      }
      case RecordTag::kMarker: {
        MarkerRecord r;
        ok = decode_record(raw, r);
        if (ok) {
          ++report_.marker_records;
          visitor_.on_marker(r, ticks_.extend(r.tick));
        }
        break;
      }
      case RecordTag::kEvent: {
        EventRecord r;
        ok = decode_record(raw, r);
        if (ok) {
          ++report_.event_records;
          if (r.kind == EventKind::kImuSamplesDropped) report_.dropped_imu_samples += r.count;
          if (r.kind == EventKind::kMagSamplesDropped) report_.dropped_mag_samples += r.count;
          if (r.kind == EventKind::kSensorReadError) report_.sensor_read_errors += r.count;
          visitor_.on_event(r, ticks_.extend(r.tick));
        }
        break;
      }
      default:
        ++report_.unknown_records;
        visitor_.on_unknown(raw);
        break;
    }
    if (!ok) ++report_.malformed_records;
  }
}

ReadReport read_recording(std::span<const std::uint8_t> file, RecordVisitor& visitor) {
  RecordingReader reader(visitor);
  reader.feed(file);
  return reader.finish();
}

}  // namespace imurig::fw::rec
