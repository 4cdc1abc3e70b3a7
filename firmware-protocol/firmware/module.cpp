#include "firmware-protocol/firmware/module.hpp"

#include <type_traits>

#include "firmware-protocol/crc32.hpp"
#include "firmware-protocol/crc32c.hpp"
#include "firmware-protocol/firmware/bno055_registers.hpp"
#include "firmware-protocol/firmware/ticks.hpp"

namespace imurig::fw {
namespace {

constexpr std::uint64_t kMinFreeBytes = 64 * 1024;  // to start a recording without a duration
// The sampler compares 32-bit ticks, valid within 2^31 µs: a longer duration's end is handed to
// it once it is nearer than this.
constexpr std::uint64_t kSamplerEndHorizonUs = 1ull << 30;
constexpr std::uint32_t kSensorCheckPeriodUs = 1'000'000;

/// Records bytes per second of a configuration, with the block overhead (512 / 492).
std::uint64_t recording_bytes(const SensorConfig& c, std::uint32_t duration_ms) {
  const std::uint64_t imu =
      (rec::kRecordHeaderSize + rec::kImuPayloadSize) * 1'000'000ull / c.imu_period_us;
  const std::uint64_t mag = c.mag_period_us == 0 ? 0
                                                 : (rec::kRecordHeaderSize + rec::kMagPayloadSize) *
                                                       1'000'000ull / c.mag_period_us;
  const std::uint64_t temp = c.temp_period_us == 0
                                 ? 0
                                 : (rec::kRecordHeaderSize + rec::kTemperaturePayloadSize) *
                                           1'000'000ull / c.temp_period_us +
                                       1;
  const std::uint64_t per_s = (imu + mag + temp) * rec::kBlockSize / rec::kBlockDataSize + 1;
  return per_s * duration_ms / 1000 + 4 * rec::kBlockSize;
}

class NullVisitor final : public rec::RecordVisitor {};
NullVisitor g_null_visitor;

}  // namespace

Module::Module(const hal::Hal& hal, const ModuleOptions& options)
    : hal_(hal),
      options_(options),
      driver_(hal_.imu),
      sampler_(hal_, driver_),
      writer_(pool_),
      decoder_(rx_frame_) {}

std::uint64_t Module::now_us64() {
  const std::uint32_t t = hal_.clock.now_us();
  if (t < clock_last_) ++clock_high_;
  clock_last_ = t;
  return (static_cast<std::uint64_t>(clock_high_) << 32) | t;
}

void Module::boot() {
  // A lone delimiter ends whatever partial frame the host's decoder holds from before a reset.
  tx_[0] = kFrameDelimiter;
  tx_used_ = 1;
  const std::uint32_t now = hal_.clock.now_us();
  clock_last_ = now;
  clock_high_ = 0;
  driver_.begin(config_, true, now, options_.sensor_probe_timeout_ms * 1000);
  sensor_phase_ = SensorPhase::kConfiguring;
  sensor_check_tick_ = now;
  if (hal_.storage.mounted()) {
    storage_phase_ = StoragePhase::kScanning;
    scan_index_ = 0;
    free_bytes_ = hal_.storage.free_bytes();
  } else {
    storage_phase_ = StoragePhase::kUnavailable;
  }
  last_sync_tick_ = now;
  stream_last_flush_ = now;
}

// ---- main loop ------------------------------------------------------------------------------

PollHint Module::poll() {
  skipped_for_slack_ = false;
  sample_if_due();
  now_ = hal_.clock.now_us();
  now_us64();
  step_sensor();
  sample_if_due();
  step_storage();
  sample_if_due();
  step_request();
  sample_if_due();
  step_read_job();
  sample_if_due();
  step_stream();
  step_link(false);
  sample_if_due();
  return hint();
}

void Module::sample_if_due() {
  if (!options_.sampling_in_interrupt) sampler_.service();
}

bool Module::fits(std::uint32_t budget_us) {
  if (options_.sampling_in_interrupt || !sampler_.active()) return true;
  const std::uint32_t now = hal_.clock.now_us();
  const auto slack = static_cast<std::int32_t>(sampler_.next_deadline() - now);
  if (slack >= 0 && static_cast<std::uint32_t>(slack) >= budget_us) return true;
  skipped_for_slack_ = true;
  return false;
}

PollHint Module::hint() {
  PollHint h;
  const bool rec_busy = rec_phase_ == RecPhase::kFinishing || rec_phase_ == RecPhase::kClosing ||
                        rec_phase_ == RecPhase::kWritingInfo;
  h.more_work = writer_.queued_blocks() > 0 || rec_busy ||
                storage_phase_ == StoragePhase::kScanning ||
                storage_phase_ == StoragePhase::kRecovering || rx_pos_ < rx_len_ ||
                rx_link_maybe_more_ || job_count_ > 0 || tx_used_ > 0 ||
                (rec_phase_ == RecPhase::kRecording && sampler_.recording_ended());
  const std::uint32_t now = hal_.clock.now_us();
  auto wake = [&h, now](std::uint32_t t) {
    if (!h.has_wake || static_cast<std::int32_t>(t - h.wake_tick) < 0) {
      h.has_wake = true;
      h.wake_tick = tick_reached(now, t) ? now : t;
    }
  };
  if (skipped_for_slack_) {
    // Work waits for the next sample: nothing to do before that deadline.
    h.more_work = false;
  }
  if (!options_.sampling_in_interrupt && sampler_.active()) wake(sampler_.next_deadline());
  if (sensor_phase_ == SensorPhase::kConfiguring) {
    wake(driver_.wake_tick());
  } else if (!sampler_.active()) {
    wake(sensor_check_tick_ + kSensorCheckPeriodUs);
  }
  // Deadlines only for work that exists (a deadline in the past would mean "poll at once").
  if (rec_phase_ == RecPhase::kRecording) {
    if (stored_bytes_ != synced_bytes_) wake(last_sync_tick_ + options_.sync_period_ms * 1000);
    if (rec_end_us_ != 0 && !sampler_end_set_) {
      wake(static_cast<std::uint32_t>(rec_end_us_ - kSamplerEndHorizonUs));
    }
  }
  if (stream_on_) {
    wake(stream_last_flush_ + options_.stream_flush_ms * 1000);  // moves on in step_stream
    if (stream_end_us_ != 0) wake(static_cast<std::uint32_t>(stream_end_us_));
  }
  return h;
}

// ---- sensor ---------------------------------------------------------------------------------

bool Module::sensor_ok() const {
  return sensor_phase_ == SensorPhase::kOk && sampler_.sensor_responding();
}

void Module::step_sensor() {
  if (sensor_phase_ != SensorPhase::kConfiguring) {
    // While nothing samples, check now and then that the chip still answers; a chip that was
    // lost is probed and configured again (it may have been reset into CONFIG mode).
    if (sampler_.active() || !tick_reached(now_, sensor_check_tick_ + kSensorCheckPeriodUs)) return;
    sensor_check_tick_ = now_;
    if (sensor_phase_ == SensorPhase::kOk) {
      std::array<std::uint8_t, 1> id{};
      if (hal_.imu.read(bno055reg::kRegChipId, id) == hal::Status::kOk &&
          id[0] == bno055::kChipId) {
        return;
      }
      ++sensor_errors_;
      sensor_phase_ = SensorPhase::kFailed;
      sensor_failure_ = Bno055Driver::Failure::kNoAnswer;
      return;
    }
    driver_.begin(config_, true, now_, 0);  // one probe attempt per check period
    sensor_phase_ = SensorPhase::kConfiguring;
    quiet_reprobe_ = true;
  }
  if (!fits(options_.budget_request_us)) return;
  const Bno055Driver::Progress p = driver_.step(hal_.clock.now_us());
  if (p == Bno055Driver::Progress::kDone) {
    config_ = driver_.config();
    sensor_phase_ = SensorPhase::kOk;
    sensor_failure_ = Bno055Driver::Failure::kNone;
    quiet_reprobe_ = false;
    sensor_check_tick_ = now_;
    if (stream_on_) {
      sampler_lock();
      start_sampling_if_needed(hal_.clock.now_us() + kStartLeadUs);
      sampler_unlock();
    }
    if (configure_pending_) {
      configure_pending_ = false;
      if (!answer_deferred(configure_key_, configure_session_)) return;
      respond(ConfigureResponse{config_}, configure_request_id_, MessageType::kConfigureRequest);
    }
  } else if (p == Bno055Driver::Progress::kFailed) {
    if (!quiet_reprobe_) ++sensor_errors_;
    quiet_reprobe_ = false;
    sensor_phase_ = SensorPhase::kFailed;
    sensor_failure_ = driver_.failure();
    sensor_check_tick_ = now_;
    if (stream_on_) stop_stream();
    if (configure_pending_) {
      configure_pending_ = false;
      if (!answer_deferred(configure_key_, configure_session_)) return;
      send_error(ErrorCode::kSensorError, MessageType::kConfigureRequest, configure_request_id_,
                 static_cast<std::uint32_t>(sensor_failure_));
    }
  }
}

// ---- storage --------------------------------------------------------------------------------

bool Module::storage_ok() const {
  return storage_phase_ != StoragePhase::kUnavailable && !storage_full_ && !storage_failed_;
}

void Module::refresh_free_bytes() {
  free_bytes_ = hal_.storage.free_bytes();
}

void Module::step_storage() {
  switch (storage_phase_) {
    case StoragePhase::kUnavailable:
      return;
    case StoragePhase::kScanning:
      step_scan();
      return;
    case StoragePhase::kRecovering:
      step_recover();
      return;
    case StoragePhase::kReady:
      step_recording_storage();
      return;
  }
}

void Module::step_scan() {
  if (!fits(options_.budget_storage_read_us)) return;
  hal::FileName name;
  std::uint32_t size = 0;
  const hal::Status st = hal_.storage.list(scan_index_, name, size);
  if (st != hal::Status::kOk) {
    if (st != hal::Status::kNotFound) ++storage_errors_;
    recover_index_ = table_.first_unsummarized();
    storage_phase_ = recover_index_ >= 0 ? StoragePhase::kRecovering : StoragePhase::kReady;
    return;
  }
  ++scan_index_;
  std::uint32_t number = 0;
  if (!parse_data_file_name(name.view(), number)) return;
  // The header block names the recording. A file without a complete header block (a power
  // loss right after its creation) holds no data and is left alone.
  std::size_t got = 0;
  const auto head = std::span(block_).first(rec::kBlockSize);
  if (hal_.storage.read(name.view(), 0, head, got) != hal::Status::kOk || got < rec::kBlockSize) {
    return;
  }
  rec::BlockInfo info;
  rec::RecordingHeader header;
  const rec::ConstBlockSpan block(head.data(), rec::kBlockSize);
  if (rec::parse_block(block, info) != rec::BlockStatus::kOk ||
      rec::decode_header(rec::block_data(block, info), header) != rec::HeaderStatus::kOk) {
    return;
  }
  if (table_.find(header.name.view()) >= 0) return;  // duplicate name: the first one wins
  StoredRecording* entry = table_.add(number, header.name);
  if (entry == nullptr) return;  // table full: the rest stays on the card, unlisted
  const hal::FileName inf = info_file_name(number);
  RecordingInfo summary;
  if (hal_.storage.read(inf.view(), 0, std::span(block_).first(kInfoMaxSize), got) ==
          hal::Status::kOk &&
      decode_info(std::span<const std::uint8_t>(block_).first(got), summary) &&
      summary.name == header.name &&
      (summary.size_bytes == size ||
       ((summary.flags & kRecordingInterrupted) != 0 && summary.size_bytes <= size))) {
    summary.flags = static_cast<std::uint8_t>(summary.flags & ~kRecordingActive);
    entry->info = summary;
    entry->summarized = true;
  }
}

void Module::step_recover() {
  if (recover_index_ < 0 || static_cast<std::size_t>(recover_index_) >= table_.size()) {
    recover_index_ = table_.first_unsummarized();
    if (recover_index_ < 0) {
      storage_phase_ = StoragePhase::kReady;
      refresh_free_bytes();
      return;
    }
  }
  if (!fits(options_.budget_storage_read_us)) return;
  StoredRecording& entry = table_.at(static_cast<std::size_t>(recover_index_));
  if (!recover_reader_) {
    recover_reader_.emplace(g_null_visitor);
    recover_pos_ = 0;
    recover_crc_ = 0;
    recover_valid_end_ = 0;
    recover_valid_crc_ = 0;
  }
  std::size_t ask = options_.storage_read_chunk;
  if (ask > block_.size()) ask = block_.size();
  ask -= ask % rec::kBlockSize;
  if (ask == 0) ask = rec::kBlockSize;
  std::size_t got = 0;
  const hal::FileName name = data_file_name(entry.number);
  if (hal_.storage.read(name.view(), recover_pos_, std::span(block_).first(ask), got) !=
      hal::Status::kOk) {
    ++storage_errors_;
    got = 0;
  }
  // Block by block, so the file can be cut back (logically) after its last valid block.
  for (std::size_t i = 0; i < got; i += rec::kBlockSize) {
    const std::size_t n = got - i < rec::kBlockSize ? got - i : rec::kBlockSize;
    const auto part = std::span<const std::uint8_t>(block_).subspan(i, n);
    const std::uint32_t ok_before = recover_reader_->report().blocks_ok;
    recover_reader_->feed(part);
    recover_crc_ = crc32c(part, recover_crc_);
    recover_pos_ += static_cast<std::uint32_t>(n);
    if (recover_reader_->report().blocks_ok != ok_before) {
      recover_valid_end_ = recover_pos_;
      recover_valid_crc_ = recover_crc_;
    }
  }
  if (got == ask) return;  // more to read
  // PROTOCOL.md §7.5: the recording is listed up to its last valid block, with the CRC-32C of what
  // it keeps; torn, stale or erased sectors beyond are not served (the card's file keeps them,
  // the summary's size bounds every download).
  const rec::ReadReport& report = recover_reader_->finish();
  const bool complete = report.complete() && recover_valid_end_ == recover_pos_;
  entry.info.size_bytes = recover_valid_end_;
  entry.info.imu_samples = report.imu_records;
  entry.info.mag_samples = report.mag_records;
  entry.info.crc32c = recover_valid_crc_;
  entry.info.flags = complete ? 0 : kRecordingInterrupted;
  entry.summarized = true;
  write_info(entry);
  recover_reader_.reset();
  recover_index_ = table_.first_unsummarized();
}

bool Module::write_info(const StoredRecording& entry) {
  std::array<std::uint8_t, kInfoMaxSize> bytes{};
  const std::size_t n = encode_info(entry.info, bytes);
  const hal::FileName name = info_file_name(entry.number);
  hal_.storage.remove(name.view());  // a stale summary from before a power loss
  if (n == 0 || hal_.storage.create(name.view()) != hal::Status::kOk) {
    ++storage_errors_;
    return false;
  }
  const bool ok =
      hal_.storage.append(std::span<const std::uint8_t>(bytes).first(n)) == hal::Status::kOk;
  const bool closed = hal_.storage.close() == hal::Status::kOk;
  if (!ok || !closed) ++storage_errors_;
  return ok && closed;
}

void Module::step_recording_storage() {
  switch (rec_phase_) {
    case RecPhase::kIdle:
      return;
    case RecPhase::kRecording:
    case RecPhase::kFinishing: {
      if (rec_phase_ == RecPhase::kRecording) {
        if (sampler_.recording_ended()) {
          begin_finish();
        } else {
          update_sampler_end();
        }
      }
      if (rec_phase_ == RecPhase::kFinishing && !writer_.closed()) {
        sampler_lock();
        writer_.finish();
        sampler_unlock();
      }
      const std::span<const std::uint8_t> block = writer_.front_block();
      if (!block.empty()) {
        if (!fits(options_.budget_storage_write_us)) return;
        const hal::Status st = hal_.storage.append(block);
        if (st != hal::Status::kOk) {
          abort_recording(st == hal::Status::kNoSpace ? ErrorCode::kStorageFull
                                                      : ErrorCode::kStorageError);
          return;
        }
        stored_crc_ = crc32c(block, stored_crc_);
        stored_bytes_ += static_cast<std::uint32_t>(block.size());
        free_bytes_ = free_bytes_ > block.size() ? free_bytes_ - block.size() : 0;
        storage_failed_ = false;
        writer_.pop_block();
        return;  // one storage operation per slice
      }
      if (rec_phase_ == RecPhase::kFinishing) {
        if (writer_.closed()) rec_phase_ = RecPhase::kClosing;
        return;
      }
      if (stored_bytes_ != synced_bytes_ &&
          tick_reached(now_, last_sync_tick_ + options_.sync_period_ms * 1000)) {
        if (!fits(options_.budget_storage_write_us)) return;
        last_sync_tick_ = now_;
        if (hal_.storage.sync() == hal::Status::kOk) {
          synced_bytes_ = stored_bytes_;
        } else {
          ++storage_errors_;
          storage_failed_ = true;
        }
      }
      return;
    }
    case RecPhase::kClosing: {
      if (!fits(options_.budget_storage_write_us)) return;
      if (hal_.storage.close() != hal::Status::kOk) {
        ++storage_errors_;
        storage_failed_ = true;
      }
      StoredRecording& entry = active_entry();
      final_stats_ = writer_.stats();
      entry.info.size_bytes = stored_bytes_;
      entry.info.imu_samples = final_stats_.imu_records;
      entry.info.mag_samples = final_stats_.mag_records;
      entry.info.crc32c = stored_crc_;
      entry.info.flags = 0;
      entry.summarized = true;
      rec_phase_ = RecPhase::kWritingInfo;
      return;
    }
    case RecPhase::kWritingInfo: {
      if (!fits(options_.budget_storage_write_us)) return;
      const StoredRecording& entry = active_entry();
      write_info(entry);
      refresh_free_bytes();
      rec_phase_ = RecPhase::kIdle;
      if (stop_pending_) {
        stop_pending_ = false;
        if (!answer_deferred(stop_key_, stop_session_)) return;
        StopRecordingResponse r;
        r.was_recording = true;
        r.recording = entry.info;
        respond(r, stop_request_id_, MessageType::kStopRecordingRequest);
      }
      return;
    }
  }
}

// ---- recording ------------------------------------------------------------------------------

void Module::freeze_recording_counters() {
  const std::uint32_t missed =
      sampler_.counters().missed_slots.load(std::memory_order_relaxed) - missed_at_start_;
  frozen_sampler_drops_ = missed;
  const std::uint64_t now = now_us64();
  std::uint64_t end = now;
  if (rec_end_us_ != 0 && end > rec_end_us_) end = rec_end_us_;
  frozen_elapsed_ms_ =
      end > rec_start_us_ ? static_cast<std::uint32_t>((end - rec_start_us_) / 1000) : 0;
}

void Module::begin_finish() {
  freeze_recording_counters();
  sampler_lock();
  sampler_.detach_recording();
  stop_sampling_if_unused();
  writer_.finish();
  sampler_unlock();
  rec_phase_ = RecPhase::kFinishing;
}

void Module::abort_recording(ErrorCode cause) {
  freeze_recording_counters();
  sampler_lock();
  sampler_.detach_recording();
  stop_sampling_if_unused();
  sampler_unlock();
  final_stats_ = writer_.stats();
  ++storage_errors_;
  if (cause == ErrorCode::kStorageFull) {
    storage_full_ = true;
  } else {
    storage_failed_ = true;
  }
  while (!writer_.front_block().empty()) writer_.pop_block();  // cannot be stored any more
  hal_.storage.close();  // keeps what was appended (FAT: up to the last cluster written)
  rec_phase_ = RecPhase::kIdle;
  // The file ends without its final block: a recovery scan counts what it really holds and
  // writes its summary, flagged interrupted.
  StoredRecording& entry = active_entry();
  entry.summarized = false;
  entry.info.flags = 0;
  recover_index_ = table_.find_number(rec_number_);
  storage_phase_ = StoragePhase::kRecovering;
  if (stop_pending_) {
    stop_pending_ = false;
    if (!answer_deferred(stop_key_, stop_session_)) return;
    send_error(cause, MessageType::kStopRecordingRequest, stop_request_id_);
  }
}

void Module::update_sampler_end() {
  if (rec_end_us_ == 0 || sampler_end_set_) return;
  const std::uint64_t now = now_us64();
  if (rec_end_us_ > now && rec_end_us_ - now > kSamplerEndHorizonUs) return;
  sampler_lock();
  sampler_.set_end(static_cast<std::uint32_t>(rec_end_us_));
  sampler_unlock();
  sampler_end_set_ = true;
}

void Module::start_sampling_if_needed(std::uint32_t origin) {
  if (!sampler_.active()) sampler_.start(config_, origin);
}

void Module::stop_sampling_if_unused() {
  if (!sampler_.recording() && !stream_on_) sampler_.stop();
}

RecordingInfo Module::active_info() const {
  const rec::WriterStats& s = writer_.stats();
  RecordingInfo info;
  info.name = last_name_;
  // PROTOCOL.md §3.10: the bytes on the card so far (Status bytes_written) and their CRC; the
  // sample counts include the blocks still waiting for the card.
  info.size_bytes = stored_bytes_;
  info.imu_samples = s.imu_records;
  info.mag_samples = s.mag_records;
  info.crc32c = stored_crc_;
  info.flags = kRecordingActive;
  return info;
}

void Module::forget_last_recording() {
  // PROTOCOL.md §3.9: Status names no recording once the last one is deleted, and its counters
  // go with it.
  rec_number_ = 0;
  last_name_ = RecordingName{};
  final_stats_ = rec::WriterStats{};
  frozen_sampler_drops_ = 0;
  frozen_elapsed_ms_ = 0;
}

// ---- link -----------------------------------------------------------------------------------

void Module::step_request() {
  if (!fits(options_.budget_request_us)) return;
  // Drains the link until one frame is decoded and answered, or the link is empty, or
  // kRxBytesPerSlice bytes were looked at: garbage costs only its decoding (~12 cycles a byte),
  // so a burst of noise, an oversized frame or bytes without a delimiter are dropped at line
  // rate and the next good frame is answered within the normal latency (PROTOCOL.md §2.3).
  std::size_t looked_at = 0;
  while (looked_at < kRxBytesPerSlice) {
    if (rx_pos_ == rx_len_) {
      rx_pos_ = 0;
      rx_len_ = hal_.link.read(rx_chunk_);
      // A full chunk may leave more bytes waiting in the link: the board's "byte received" wake
      // will not come for them, so the next poll must come at once (hint()).
      rx_link_maybe_more_ = rx_len_ == rx_chunk_.size();
      if (rx_len_ == 0) return;
    }
    const FrameDecoder::FeedResult r =
        decoder_.feed(std::span<const std::uint8_t>(rx_chunk_).subspan(rx_pos_, rx_len_ - rx_pos_));
    rx_pos_ += r.consumed;
    looked_at += r.consumed;
    if (r.status == FrameStatus::kFrame || r.status == FrameStatus::kUnsupportedVersion) {
      dispatch(decoder_.frame());
      return;  // one request per slice
    }
    // Other errors (CRC, COBS, length): the frame is dropped; the host retries on its timeout.
  }
}

void Module::step_link(bool force) {
  if (tx_used_ == 0) return;
  if (!force) {
    // While a download runs, batch its blocks into large writes: each write costs ~0.2 ms on
    // the Due, so writing once per block of 512 bytes would halve the throughput.
    if (job_count_ > 0) {
      const ReadJob& j = jobs_[0];
      const std::uint32_t left = j.end - j.pos;
      const std::size_t next = max_encoded_frame_size(kBlockResponseHeaderSize +
                                                      (left < j.block_size ? left : j.block_size));
      if (kTxBufferSize - tx_used_ >= next) return;
    }
    if (!fits(options_.budget_link_write_us)) return;
  }
  std::size_t chunk = tx_used_;
  if (options_.link_write_chunk != 0 && chunk > options_.link_write_chunk) {
    chunk = options_.link_write_chunk;
  }
  const std::size_t n = hal_.link.write(std::span<const std::uint8_t>(tx_).first(chunk));
  if (n == 0) return;
  for (std::size_t i = n; i < tx_used_; ++i) tx_[i - n] = tx_[i];
  tx_used_ -= n;
}

bool Module::reserve_tx(std::size_t bytes) {
  if (kTxBufferSize - tx_used_ >= bytes) return true;
  step_link(true);
  if (kTxBufferSize - tx_used_ >= bytes) return true;
  ++tx_overflows_;  // the host is not draining the link: the frame is lost, it will retry
  return false;
}

template <class M>
std::size_t Module::send(const M& msg, std::uint16_t id) {
  if (!reserve_tx(max_encoded_frame_size(M::kMaxPayloadSize))) return 0;
  const std::size_t n = encode_message(msg, id, tx_tail());
  tx_used_ += n;
  return n;
}

void Module::cache(MessageType request, std::uint16_t id, std::size_t frame_size) {
  // The answer of a state-changing request, success or error, is what a retry with the same id
  // gets again (PROTOCOL.md §4.2); id 0 is never cached. The frame is the last one in tx_.
  if (frame_size == 0 || id == 0 || !is_state_changing(request)) return;
  // request_key_ is the request being answered (deferred answers set it back to theirs); an
  // answer of an older session is not cached for the new one.
  if (request_key_.type != request || request_key_.request_id != id) return;
  cache_.store(request_key_,
               std::span<const std::uint8_t>(tx_).subspan(tx_used_ - frame_size, frame_size));
}

bool Module::answer_deferred(const RequestKey& key, std::uint32_t session) {
  // The host that asked has gone (another session opened meanwhile): its answer would reach
  // the new host under a request id the new host may be using for something else.
  if (session != session_) return false;
  request_key_ = key;
  return true;
}

template <class M>
void Module::respond(const M& msg, std::uint16_t id, MessageType request) {
  cache(request, id, send(msg, id));
}

void Module::send_error(ErrorCode code, MessageType request, std::uint16_t id,
                        std::uint32_t detail) {
  ErrorResponse e;
  e.code = code;
  e.request_type = to_byte(request);
  e.supported_version = kProtocolVersion;
  e.detail = detail;
  const std::size_t n = send(e, id);
  // kBusy means "not now": a retry with the same id must be executed, not answered kBusy again.
  if (code != ErrorCode::kBusy) cache(request, id, n);
}

template <class M>
void Module::decode_and_handle(const FrameView& frame) {
  M m;
  const DecodeStatus st = decode_message(frame, m);
  if (st != DecodeStatus::kOk) {
    std::uint32_t detail = static_cast<std::uint32_t>(st);
    if constexpr (std::is_same_v<M, ConfigureRequest>) {
      // PROTOCOL.md §3.5: the detail of kInvalidArgument names the first invalid field.
      if (st == DecodeStatus::kInvalidValue) {
        ByteReader r(frame.payload);
        detail = static_cast<std::uint32_t>(validate(read_sensor_config(r)));
      }
    }
    send_error(to_error_code(st), M::kType, frame.header.request_id, detail);
    return;
  }
  handle(m, frame.header.request_id);
}

void Module::dispatch(const FrameView& frame) {
  const std::uint16_t id = frame.header.request_id;
  if (const std::optional<ErrorResponse> e = check_request_header(frame.header)) {
    send(*e, id);
    return;
  }
  rx_time_us_ = now_us64();
  const MessageType type = frame.header.type;
  request_key_ = request_key(type, id, frame.payload);
  if (is_state_changing(type)) {
    const std::span<const std::uint8_t> cached = cache_.find(request_key_);
    if (!cached.empty()) {
      if (reserve_tx(cached.size())) {
        for (std::size_t i = 0; i < cached.size(); ++i) tx_[tx_used_ + i] = cached[i];
        tx_used_ += cached.size();
      }
      return;
    }
    // A retry (same id and payload, same session) of a request still executing: its answer
    // follows when it completes.
    if (configure_pending_ && request_key_ == configure_key_ && session_ == configure_session_) {
      return;
    }
    if (stop_pending_ && request_key_ == stop_key_ && session_ == stop_session_) return;
  }
  switch (type) {
    case MessageType::kIdentifyRequest:
      return decode_and_handle<IdentifyRequest>(frame);
    case MessageType::kConfigureRequest:
      return decode_and_handle<ConfigureRequest>(frame);
    case MessageType::kReadConfigRequest:
      return decode_and_handle<ReadConfigRequest>(frame);
    case MessageType::kTimeSyncRequest:
      return decode_and_handle<TimeSyncRequest>(frame);
    case MessageType::kStartRecordingRequest:
      return decode_and_handle<StartRecordingRequest>(frame);
    case MessageType::kStopRecordingRequest:
      return decode_and_handle<StopRecordingRequest>(frame);
    case MessageType::kStatusRequest:
      return decode_and_handle<StatusRequest>(frame);
    case MessageType::kListRecordingsRequest:
      return decode_and_handle<ListRecordingsRequest>(frame);
    case MessageType::kReadBlockRequest:
      return decode_and_handle<ReadBlockRequest>(frame);
    case MessageType::kDeleteRecordingRequest:
      return decode_and_handle<DeleteRecordingRequest>(frame);
    case MessageType::kStreamStartRequest:
      return decode_and_handle<StreamStartRequest>(frame);
    case MessageType::kStreamStopRequest:
      return decode_and_handle<StreamStopRequest>(frame);
    default:
      send_error(ErrorCode::kUnknownType, type, id);
      return;
  }
}

// ---- requests -------------------------------------------------------------------------------

void Module::handle(const IdentifyRequest& m, std::uint16_t id) {
  // PROTOCOL.md §4.2: a new host session (a new host process) forgets the answers cached for
  // the previous one, whose request ids the new host reuses.
  if (m.session != 0 && m.session != session_) {
    session_ = m.session;
    cache_.clear();
  }
  IdentifyResponse r;
  r.session = session_;
  r.firmware = options_.firmware;
  r.module_id = options_.module_id;
  r.sensor = driver_.ids();
  const bool mounted = storage_phase_ != StoragePhase::kUnavailable;
  r.storage_capacity_bytes = mounted ? hal_.storage.capacity_bytes() : 0;
  r.storage_free_bytes = mounted && !storage_full_ ? free_bytes_ : 0;
  r.tick_hz = 1'000'000;
  r.max_block_size = static_cast<std::uint16_t>(kMaxBlockDataSize);
  send(r, id);
}

void Module::handle(const ConfigureRequest& m, std::uint16_t id) {
  if (recording()) {
    return send_error(ErrorCode::kRecordingInProgress, ConfigureRequest::kType, id);
  }
  if (sensor_phase_ == SensorPhase::kConfiguring) {
    return send_error(ErrorCode::kBusy, ConfigureRequest::kType, id);
  }
  const ConfigField bad = validate(m.config);
  if (bad != ConfigField::kNone) {
    return send_error(ErrorCode::kInvalidArgument, ConfigureRequest::kType, id,
                      static_cast<std::uint32_t>(bad));
  }
  // The chip takes configuration only in CONFIG mode: sampling (a live stream) pauses.
  sampler_lock();
  sampler_.stop();
  sampler_unlock();
  driver_.begin(m.config, sensor_phase_ == SensorPhase::kFailed, hal_.clock.now_us(),
                options_.sensor_probe_timeout_ms * 1000);
  sensor_phase_ = SensorPhase::kConfiguring;
  configure_pending_ = true;
  configure_request_id_ = id;
  configure_key_ = request_key_;
  configure_session_ = session_;
}

void Module::handle(const ReadConfigRequest& /*m*/, std::uint16_t id) {
  send(ReadConfigResponse{config_}, id);
}

void Module::handle(const TimeSyncRequest& m, std::uint16_t id) {
  TimeSyncResponse r;
  r.host_time_ns = m.host_time_ns;
  r.module_rx_us = rx_time_us_;
  if (m.write_marker && rec_phase_ == RecPhase::kRecording && !sampler_.recording_ended()) {
    const rec::MarkerRecord marker{static_cast<std::uint32_t>(rx_time_us_),
                                   rec::MarkerKind::kHostSync, id, m.host_time_ns};
    sampler_lock();
    r.marker_written = writer_.add(marker);
    sampler_unlock();
  }
  r.module_tx_us = now_us64();
  respond(r, id, TimeSyncRequest::kType);
  // Out at once, not behind a batch of download blocks: the host's offset estimate assumes
  // symmetric delays.
  step_link(true);
}

void Module::handle(const StartRecordingRequest& m, std::uint16_t id) {
  constexpr MessageType kType = StartRecordingRequest::kType;
  if (recording()) {
    if (rec_phase_ == RecPhase::kRecording && m.name == last_name_) {
      // A retry whose cached answer is gone (PROTOCOL.md §4.2): that recording's data again.
      StartRecordingResponse r;
      r.name = header_.name;
      r.recording_id = header_.recording_id;
      r.start_time_us = header_.start_time_us;
      r.duration_ms = header_.duration_ms;
      return respond(r, id, kType);
    }
    const bool busy = rec_phase_ != RecPhase::kRecording;
    return send_error(busy ? ErrorCode::kBusy : ErrorCode::kRecordingInProgress, kType, id);
  }
  if (configure_pending_ || sensor_phase_ == SensorPhase::kConfiguring) {
    return send_error(ErrorCode::kBusy, kType, id);
  }
  if (!sensor_ok()) {
    return send_error(ErrorCode::kSensorError, kType, id,
                      static_cast<std::uint32_t>(sensor_failure_));
  }
  if (storage_phase_ == StoragePhase::kUnavailable) {
    return send_error(ErrorCode::kStorageError, kType, id);
  }
  if (storage_phase_ != StoragePhase::kReady) return send_error(ErrorCode::kBusy, kType, id);
  if (table_.find(m.name.view()) >= 0) return send_error(ErrorCode::kAlreadyExists, kType, id);
  const std::uint64_t needed =
      m.duration_ms == 0 ? kMinFreeBytes : recording_bytes(config_, m.duration_ms);
  if (table_.full() || storage_full_ || free_bytes_ < needed) {
    const std::uint64_t free = storage_full_ ? 0 : free_bytes_;
    return send_error(ErrorCode::kStorageFull, kType, id,
                      free > 0xFFFFFFFFu ? 0xFFFFFFFFu : static_cast<std::uint32_t>(free));
  }
  std::uint32_t number = table_.next_number();
  hal::Status st = hal::Status::kExists;
  for (int attempt = 0; attempt < 8 && st == hal::Status::kExists; ++attempt, ++number) {
    if (number > kMaxFileNumber) break;
    st = hal_.storage.create(data_file_name(number).view());
    if (st == hal::Status::kOk) break;
  }
  if (st != hal::Status::kOk) {
    ++storage_errors_;
    if (st == hal::Status::kNoSpace) storage_full_ = true;
    // PROTOCOL.md §3.14: kStorageFull carries the free bytes (0: the card reported full).
    if (st == hal::Status::kNoSpace) return send_error(ErrorCode::kStorageFull, kType, id, 0);
    return send_error(ErrorCode::kStorageError, kType, id, static_cast<std::uint32_t>(st));
  }
  StoredRecording* entry = table_.add(number, m.name);
  entry->info.flags = kRecordingActive;
  // The active recording is known by its file number, never by its table index: deleting an
  // older recording moves the entries behind it (PROTOCOL.md §4.3: not disturbed).
  rec_number_ = number;

  const std::uint64_t start = now_us64() + kStartLeadUs;
  header_ = rec::RecordingHeader{};
  header_.module_id = options_.module_id;
  header_.firmware = options_.firmware;
  header_.sensor = driver_.ids();
  header_.config = config_;
  header_.start_time_us = start;
  header_.tick_hz = 1'000'000;
  header_.duration_ms = m.duration_ms;
  header_.name = m.name;
  {
    // Differs between recordings (stale sectors of another recording are recognised).
    std::array<std::uint8_t, 16 + 4 + 8> seed{};
    for (std::size_t i = 0; i < 16; ++i) seed[i] = options_.module_id[i];
    store_u32(&seed[16], number);
    store_u32(&seed[20], static_cast<std::uint32_t>(start));
    store_u32(&seed[24], static_cast<std::uint32_t>(start >> 32));
    header_.recording_id = crc32(seed);
  }
  const std::uint64_t duration_us = static_cast<std::uint64_t>(m.duration_ms) * 1000;
  const auto start32 = static_cast<std::uint32_t>(start);
  sampler_lock();
  const bool begun = writer_.begin(header_);
  if (begun) {
    const bool near_end = duration_us != 0 && duration_us <= kSamplerEndHorizonUs;
    sampler_.attach_recording(&writer_, near_end,
                              start32 + static_cast<std::uint32_t>(near_end ? duration_us : 0));
    sampler_end_set_ = near_end;
    sampler_.start(config_, start32);  // the grid starts at the header's start tick
  }
  sampler_unlock();
  if (!begun) {
    hal_.storage.close();
    hal_.storage.remove(data_file_name(number).view());
    table_.remove(static_cast<std::size_t>(table_.find_number(number)));
    rec_number_ = 0;
    return send_error(ErrorCode::kInternal, kType, id);
  }
  rec_start_us_ = start;
  rec_end_us_ = duration_us == 0 ? 0 : start + duration_us;
  stored_bytes_ = 0;
  stored_crc_ = 0;
  synced_bytes_ = 0;
  last_sync_tick_ = hal_.clock.now_us();
  missed_at_start_ = sampler_.counters().missed_slots.load(std::memory_order_relaxed);
  failed_at_start_ = sampler_.counters().failed_imu_reads.load(std::memory_order_relaxed);
  frozen_sampler_drops_ = 0;
  frozen_elapsed_ms_ = 0;
  last_name_ = m.name;
  rec_phase_ = RecPhase::kRecording;

  StartRecordingResponse r;
  r.name = m.name;
  r.recording_id = header_.recording_id;
  r.start_time_us = start;
  r.duration_ms = m.duration_ms;
  respond(r, id, kType);
}

void Module::handle(const StopRecordingRequest& /*m*/, std::uint16_t id) {
  if (rec_phase_ == RecPhase::kIdle) {
    respond(StopRecordingResponse{}, id, StopRecordingRequest::kType);
    return;
  }
  if (stop_pending_) return send_error(ErrorCode::kBusy, StopRecordingRequest::kType, id);
  if (rec_phase_ == RecPhase::kRecording) begin_finish();
  // The answer (with the closed file's size and CRC) follows once the file is closed.
  stop_pending_ = true;
  stop_request_id_ = id;
  stop_key_ = request_key_;
  stop_session_ = session_;
}

StatusResponse Module::status() {
  StatusResponse s;
  s.state = recording() ? ModuleState::kRecording : ModuleState::kIdle;
  s.flags = static_cast<std::uint8_t>((stream_on_ ? kStatusStreaming : 0) |
                                      (sensor_ok() ? kStatusSensorOk : 0) |
                                      (storage_ok() ? kStatusStorageOk : 0));
  s.recording = last_name_;
  s.module_time_us = now_us64();
  const rec::WriterStats& w = rec_phase_ == RecPhase::kIdle ? final_stats_ : writer_.stats();
  std::uint32_t sampler_drops = frozen_sampler_drops_;
  if (rec_phase_ == RecPhase::kRecording) {
    const std::uint64_t now = s.module_time_us;
    s.elapsed_ms =
        now > rec_start_us_ ? static_cast<std::uint32_t>((now - rec_start_us_) / 1000) : 0;
    sampler_drops =
        sampler_.counters().missed_slots.load(std::memory_order_relaxed) - missed_at_start_;
  } else {
    s.elapsed_ms = frozen_elapsed_ms_;
  }
  s.imu_samples = w.imu_records;
  s.mag_samples = w.mag_records;
  s.bytes_written = rec_phase_ == RecPhase::kIdle ? w.file_size : stored_bytes_;
  // Two causes, counted apart (PROTOCOL.md §3.9): storage lagged (samples taken, no block
  // buffer free) or the sampler came a period or more late (grid slots never sampled).
  s.dropped_samples = w.dropped_imu + w.dropped_mag;
  s.missed_samples = sampler_drops;
  s.sensor_errors =
      sensor_errors_ + sampler_.counters().sensor_errors.load(std::memory_order_relaxed);
  s.storage_errors = storage_errors_;
  return s;
}

void Module::handle(const StatusRequest& /*m*/, std::uint16_t id) {
  send(status(), id);
}

void Module::handle(const ListRecordingsRequest& m, std::uint16_t id) {
  constexpr MessageType kType = ListRecordingsRequest::kType;
  if (storage_phase_ == StoragePhase::kUnavailable) {
    return send_error(ErrorCode::kStorageError, kType, id);
  }
  if (storage_phase_ != StoragePhase::kReady) return send_error(ErrorCode::kBusy, kType, id);
  ListRecordingsResponse r;
  r.generation = table_.generation();
  r.total = static_cast<std::uint16_t>(table_.size());
  r.first_index = m.first_index;
  for (std::size_t i = m.first_index; i < table_.size() && r.count < kMaxListEntries; ++i) {
    r.entries[r.count++] =
        recording() && table_.at(i).number == rec_number_ ? active_info() : table_.at(i).info;
  }
  send(r, id);
}

void Module::handle(const ReadBlockRequest& m, std::uint16_t id) {
  constexpr MessageType kType = ReadBlockRequest::kType;
  if (storage_phase_ == StoragePhase::kUnavailable) {
    return send_error(ErrorCode::kStorageError, kType, id);
  }
  if (storage_phase_ == StoragePhase::kScanning) return send_error(ErrorCode::kBusy, kType, id);
  const int index = table_.find(m.name.view());
  if (index < 0) return send_error(ErrorCode::kNotFound, kType, id);
  if (recording() && table_.at(static_cast<std::size_t>(index)).number == rec_number_) {
    return send_error(ErrorCode::kRecordingInProgress, kType, id);
  }
  const StoredRecording& entry = table_.at(static_cast<std::size_t>(index));
  if (!entry.summarized) return send_error(ErrorCode::kBusy, kType, id);  // being recovered
  // block_size is 1 … kMaxBlockDataSize (= max_block_size): the decoder refused any other.
  const std::uint32_t size = entry.info.size_bytes;
  ReadJob job;
  job.request_id = id;
  job.number = entry.number;
  job.file_size = size;
  job.start = m.offset < size ? m.offset : size;  // at or past the end: one empty block
  job.pos = job.start;
  job.end = m.length > size - job.start ? size : job.start + m.length;
  job.past_eof = static_cast<std::uint64_t>(m.offset) + m.length > size;
  job.block_size = m.block_size;
  // A retry of a request still being served restarts it rather than serving it twice.
  for (std::size_t i = 0; i < job_count_; ++i) {
    if (jobs_[i].request_id == id) {
      jobs_[i] = job;
      return;
    }
  }
  if (job_count_ == kMaxReadJobs) return send_error(ErrorCode::kBusy, kType, id);
  jobs_[job_count_++] = job;
}

void Module::pop_job() {
  for (std::size_t i = 1; i < job_count_; ++i) jobs_[i - 1] = jobs_[i];
  if (job_count_ > 0) --job_count_;
}

void Module::step_read_job() {
  if (job_count_ == 0) return;
  ReadJob& job = jobs_[0];
  std::uint32_t n = job.end - job.pos;
  if (n > job.block_size) n = job.block_size;
  if (kTxBufferSize - tx_used_ < max_encoded_frame_size(kBlockResponseHeaderSize + n)) {
    return;  // step_link writes the batch first
  }
  if (job.buffered < n) {
    if (!fits(options_.budget_storage_read_us)) return;
    std::uint32_t ask = n - job.buffered;
    if (options_.storage_read_chunk != 0 && ask > options_.storage_read_chunk) {
      ask = options_.storage_read_chunk;
    }
    std::size_t got = 0;
    const hal::Status st =
        hal_.storage.read(data_file_name(job.number).view(), job.pos + job.buffered,
                          std::span(block_).subspan(job.buffered, ask), got);
    if (st != hal::Status::kOk) {
      ++storage_errors_;
      send_error(ErrorCode::kStorageError, ReadBlockRequest::kType, job.request_id,
                 static_cast<std::uint32_t>(st));
      pop_job();
      return;
    }
    job.buffered = static_cast<std::uint16_t>(job.buffered + got);
    if (got < ask) {  // the file is shorter than its summary says: end the range here
      n = job.buffered;
      job.end = job.pos + n;
    }
    if (job.buffered < n) return;  // the rest of this block in the next slice
  }
  const std::size_t size =
      encode_read_block_frame(job.request_id, job.pos, job.file_size,
                              std::span<const std::uint8_t>(block_).first(n), tx_tail());
  tx_used_ += size;
  job.pos += n;
  job.buffered = 0;
  if (job.pos < job.end) return;
  // A range past the end of the file ends with a short block (PROTOCOL.md §3.11): after a full
  // last block, an empty block at the end of the file follows in the next slice.
  if (job.past_eof && n == job.block_size) return;
  pop_job();
}

void Module::handle(const DeleteRecordingRequest& m, std::uint16_t id) {
  constexpr MessageType kType = DeleteRecordingRequest::kType;
  if (storage_phase_ == StoragePhase::kUnavailable) {
    return send_error(ErrorCode::kStorageError, kType, id);
  }
  if (storage_phase_ != StoragePhase::kReady) return send_error(ErrorCode::kBusy, kType, id);
  const int index = table_.find(m.name.view());
  if (index < 0) return send_error(ErrorCode::kNotFound, kType, id);
  if (recording() && table_.at(static_cast<std::size_t>(index)).number == rec_number_) {
    return send_error(ErrorCode::kRecordingInProgress, kType, id);
  }
  const std::uint32_t number = table_.at(static_cast<std::size_t>(index)).number;
  const hal::Status st = hal_.storage.remove(data_file_name(number).view());
  if (st != hal::Status::kOk && st != hal::Status::kNotFound) {
    ++storage_errors_;
    return send_error(ErrorCode::kStorageError, kType, id, static_cast<std::uint32_t>(st));
  }
  hal_.storage.remove(info_file_name(number).view());
  for (std::size_t i = 0; i < job_count_;) {
    if (jobs_[i].number == number) {
      for (std::size_t k = i + 1; k < job_count_; ++k) jobs_[k - 1] = jobs_[k];
      --job_count_;
    } else {
      ++i;
    }
  }
  table_.remove(static_cast<std::size_t>(index));
  if (number == rec_number_) forget_last_recording();  // idle: the last recording is gone
  storage_full_ = false;
  refresh_free_bytes();
  respond(DeleteRecordingResponse{m.name}, id, kType);
}

void Module::handle(const StreamStartRequest& m, std::uint16_t id) {
  constexpr MessageType kType = StreamStartRequest::kType;
  if (sensor_phase_ == SensorPhase::kConfiguring) return send_error(ErrorCode::kBusy, kType, id);
  if (!sensor_ok()) {
    return send_error(ErrorCode::kSensorError, kType, id,
                      static_cast<std::uint32_t>(sensor_failure_));
  }
  // decimation ≥ 1: the decoder refused 0 (kInvalidArgument, detail 3).
  sampler_lock();
  sampler_.stream_ring().clear();
  sampler_.set_stream(true, m.decimation);
  stream_on_ = true;
  start_sampling_if_needed(hal_.clock.now_us() + kStartLeadUs);
  sampler_unlock();
  stream_request_id_ = id;
  stream_sequence_ = 0;
  stream_end_us_ =
      m.duration_ms == 0 ? 0 : now_us64() + static_cast<std::uint64_t>(m.duration_ms) * 1000;
  stream_last_flush_ = hal_.clock.now_us();
  respond(StreamStartResponse{m.decimation, m.duration_ms}, id, kType);
}

void Module::stop_stream() {
  sampler_lock();
  sampler_.set_stream(false, 1);
  stream_on_ = false;
  stop_sampling_if_unused();
  sampler_.stream_ring().clear();
  sampler_unlock();
}

void Module::handle(const StreamStopRequest& /*m*/, std::uint16_t id) {
  StreamStopResponse r;
  r.frames_sent = stream_on_ ? stream_sequence_ : 0;
  if (stream_on_) stop_stream();
  respond(r, id, StreamStopRequest::kType);
}

void Module::step_stream() {
  if (!stream_on_) return;
  const bool ended = stream_end_us_ != 0 && now_us64() >= stream_end_us_;
  StreamRing& ring = sampler_.stream_ring();
  const std::size_t waiting = ring.size();
  if (waiting == 0 || (!ended && waiting < kStreamWakeBytes &&
                       !tick_reached(now_, stream_last_flush_ + options_.stream_flush_ms * 1000))) {
    if (waiting == 0 && tick_reached(now_, stream_last_flush_ + options_.stream_flush_ms * 1000)) {
      stream_last_flush_ = now_;  // nothing to send this period
    }
    if (ended) stop_stream();
    return;
  }
  if (kTxBufferSize - tx_used_ < max_encoded_frame_size(StreamSamples::kMaxPayloadSize)) return;
  const std::size_t n = ring.pop(stream_payload_);
  StreamSamples s;
  s.sequence = stream_sequence_;
  s.records = std::span<const std::uint8_t>(stream_payload_).first(n);
  if (send(s, stream_request_id_) != 0) ++stream_sequence_;
  stream_last_flush_ = now_;
  if (ended && ring.size() == 0) stop_stream();  // the last records went out first
}

}  // namespace imurig::fw
