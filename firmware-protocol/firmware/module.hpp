// The IMU module's firmware core: the state machine of the Arduino Due + BNO055 + SD module behind
// the hardware interface of hal.hpp. The same source runs on the Due (firmware-protocol/arduino/)
// and in the simulated module (rig/sim/module/).
//
// Two contexts (docs/firmware.md has the scheduling argument with numbers):
//  - on_sample_timer(): the sampling context, the board's timer interrupt at every sample
//    deadline. It reads the BNO055 (one 18-byte burst per 10 ms, the magnetometer at 40 Hz,
//    the temperature at 1 Hz) and adds records to the RecordingWriter's block pool and to the
//    live-stream ring. It never waits for storage or the link, so an SD write spike of 150 ms
//    in the main context cannot move a sample.
//  - poll(): the main context, called continuously by the board's loop(). Each call does at
//    most one bounded slice of each kind of work — one storage operation (a 512-byte block
//    write, a sync, a step of closing or recovering a file), one decoded request, one download
//    block, one stream frame, one link write of batched frames — and returns a hint of when it
//    next has work (for boards that sleep, and the simulator).
// Boards without a timer interrupt set ModuleOptions::sampling_in_interrupt = false: poll() then
// services due samples before every slice, and starts a slice only if its budget fits before
// the next sample deadline.
//
// Protocol behaviour (PROTOCOL.md): every request of messages.hpp is answered; state-changing
// requests retried with the same request id get the cached answer (never executed twice);
// downloads of the recording being written are refused with kRecordingInProgress.
// Freestanding: no exceptions, RTTI or heap; every buffer is a member (sizes below), so the
// static RAM of a Module instance is sizeof(Module).
#pragma once

#include <array>
#include <cstddef>
#include <cstdint>
#include <optional>
#include <span>

#include "firmware-protocol/firmware/bno055_driver.hpp"
#include "firmware-protocol/firmware/hal.hpp"
#include "firmware-protocol/firmware/recording_table.hpp"
#include "firmware-protocol/firmware/sampler.hpp"
#include "firmware-protocol/frame_decoder.hpp"
#include "firmware-protocol/message_codec.hpp"
#include "firmware-protocol/messages.hpp"
#include "firmware-protocol/recording_reader.hpp"
#include "firmware-protocol/recording_writer.hpp"
#include "firmware-protocol/response_cache.hpp"

namespace imurig::fw {

inline constexpr FirmwareVersion kFirmwareVersion{1, 0, 0};

struct ModuleOptions {
  ModuleId module_id{};  // the SAM3X8E unique id
  FirmwareVersion firmware = kFirmwareVersion;
  /// true: the board calls on_sample_timer() from its timer interrupt (the Due). false: poll()
  /// samples (no interrupt; an SD write spike then delays samples).
  bool sampling_in_interrupt = true;
  std::uint32_t sync_period_ms = 1000;  // storage sync while recording: bounds a power loss
  std::uint32_t sensor_probe_timeout_ms = 1000;  // BNO055 power-on reset takes 650 ms
  std::uint32_t stream_flush_ms = 100;           // a stream frame at least this often
  std::uint32_t storage_read_chunk = 4096;       // bytes read per download slice
  std::uint32_t link_write_chunk = 0;            // bytes per link write (0: whole batch)
  // Slice budgets in µs, used only without the interrupt: a slice starts only if its budget
  // fits before the next sample deadline.
  std::uint32_t budget_storage_write_us = 2500;
  std::uint32_t budget_storage_read_us = 2500;
  std::uint32_t budget_request_us = 1000;
  std::uint32_t budget_link_write_us = 2000;
};

/// What poll() tells the board about its next work.
struct PollHint {
  bool more_work = false;  // poll again at once
  bool has_wake = false;   // else: nothing before wake_tick (or a received byte)
  std::uint32_t wake_tick = 0;
};

class Module {
 public:
  static constexpr std::size_t kWriterSlots = 16;  // 8 KiB: ~3.9 s of data at 2.1 kB/s
  static constexpr std::size_t kTxBufferSize = 2 * kMaxEncodedFrameSize;
  static constexpr std::size_t kRxFrameSize = 512;  // requests are ≤ 52 bytes; room for
                                                    // newer versions' frames to be answered
  static constexpr std::size_t kRxChunkSize = 256;
  // Link bytes one request slice may decode when they hold no good frame (garbage). Decoding
  // costs ~12 cycles a byte: 4 KiB take ~0.6 ms at 84 MHz, a fraction of a request's budget.
  static constexpr std::size_t kRxBytesPerSlice = 4096;
  static constexpr std::size_t kMaxReadJobs = 4;
  static constexpr std::uint32_t kStartLeadUs = 1000;   // first sample after a start
  static constexpr std::size_t kStreamWakeBytes = 400;  // a stream frame's worth of records

  Module(const hal::Hal& hal, const ModuleOptions& options);
  Module(const Module&) = delete;
  Module& operator=(const Module&) = delete;

  /// Once after power-on (main context): starts the card scan and the BNO055 probe and
  /// configuration (both continue in poll()), and sends a frame delimiter so the host's decoder
  /// drops any partial frame from before the reset.
  void boot();
  /// Main context: one bounded slice of each kind of pending work.
  PollHint poll();
  /// Sampling context (timer interrupt).
  void on_sample_timer() { sampler_.service(); }
  /// The sampling context left work for the main context (a sealed block, stream records, the
  /// recording's end): a board that sleeps between polls wakes the main loop.
  bool main_work_pending() {
    return writer_.queued_blocks() > 0 || sampler_.stream_ring().size() >= kStreamWakeBytes ||
           sampler_.recording_ended();
  }

  // ---- state, for the board and tests (main context) ----
  StatusResponse status();
  const SensorConfig& active_config() const { return config_; }
  bool sensor_ok() const;
  bool storage_ok() const;
  bool recording() const { return rec_phase_ != RecPhase::kIdle; }
  /// Boot finished: the sensor is configured (or failed) and the card scanned and recovered (or
  /// absent). Before that, requests that need them are answered kBusy.
  bool ready() const {
    return sensor_phase_ != SensorPhase::kConfiguring &&
           storage_phase_ != StoragePhase::kScanning && storage_phase_ != StoragePhase::kRecovering;
  }
  std::uint64_t now_us64();
  const FrameDecoderStats& decoder_stats() const { return decoder_.stats(); }
  const SamplerCounters& sampler_counters() const { return sampler_.counters(); }

 private:
  enum class SensorPhase : std::uint8_t { kConfiguring, kOk, kFailed };
  enum class StoragePhase : std::uint8_t { kUnavailable, kScanning, kRecovering, kReady };
  enum class RecPhase : std::uint8_t { kIdle, kRecording, kFinishing, kClosing, kWritingInfo };

  struct ReadJob {
    std::uint16_t request_id = 0;
    std::uint32_t number = 0;  // file number of the recording
    std::uint32_t file_size = 0;
    std::uint32_t start = 0;  // as requested (a retry with the same id restarts here)
    std::uint32_t pos = 0;    // next block's offset
    std::uint32_t end = 0;    // min(offset + length, file size)
    std::uint16_t block_size = 0;
    std::uint16_t buffered = 0;  // bytes of the next block already read
    bool past_eof = false;       // the range reaches past the end: the end is marked by a short
                                 // (possibly empty) block
  };

  // main-loop slices
  bool fits(std::uint32_t budget_us);
  void sample_if_due();
  void step_sensor();
  void step_storage();
  void step_scan();
  void step_recover();
  void step_recording_storage();
  void step_request();
  void step_read_job();
  void pop_job();
  void step_stream();
  void stop_stream();
  void step_link(bool force);
  bool reserve_tx(std::size_t bytes);
  PollHint hint();

  // requests
  void dispatch(const FrameView& frame);
  void handle(const IdentifyRequest& m, std::uint16_t id);
  void handle(const ConfigureRequest& m, std::uint16_t id);
  void handle(const ReadConfigRequest& m, std::uint16_t id);
  void handle(const TimeSyncRequest& m, std::uint16_t id);
  void handle(const StartRecordingRequest& m, std::uint16_t id);
  void handle(const StopRecordingRequest& m, std::uint16_t id);
  void handle(const StatusRequest& m, std::uint16_t id);
  void handle(const ListRecordingsRequest& m, std::uint16_t id);
  void handle(const ReadBlockRequest& m, std::uint16_t id);
  void handle(const DeleteRecordingRequest& m, std::uint16_t id);
  void handle(const StreamStartRequest& m, std::uint16_t id);
  void handle(const StreamStopRequest& m, std::uint16_t id);
  template <class M>
  void decode_and_handle(const FrameView& frame);

  // responses: send() encodes into the batch (the frame size, 0 if the link is not draining);
  // respond() also caches the answer of a state-changing request for retries.
  template <class M>
  std::size_t send(const M& msg, std::uint16_t id);
  template <class M>
  void respond(const M& msg, std::uint16_t id, MessageType request);
  void send_error(ErrorCode code, MessageType request, std::uint16_t id, std::uint32_t detail = 0);
  std::span<std::uint8_t> tx_tail() { return std::span(tx_).subspan(tx_used_); }
  void cache(MessageType request, std::uint16_t id, std::size_t frame_size);
  /// Before a deferred answer (Configure, Stop): false if the asking session is gone.
  bool answer_deferred(const RequestKey& key, std::uint32_t session);

  // recording
  void begin_finish();
  void abort_recording(ErrorCode cause);
  void freeze_recording_counters();
  RecordingInfo active_info() const;
  /// The table entry of the active recording (main context; exists while recording).
  StoredRecording& active_entry() {
    return table_.at(static_cast<std::size_t>(table_.find_number(rec_number_)));
  }
  void forget_last_recording();
  void update_sampler_end();
  void sampler_lock() { hal_.timer.lock(); }
  void sampler_unlock() { hal_.timer.unlock(); }
  void start_sampling_if_needed(std::uint32_t origin);
  void stop_sampling_if_unused();
  void refresh_free_bytes();
  bool write_info(const StoredRecording& entry);

  hal::Hal hal_;
  ModuleOptions options_;
  Bno055Driver driver_;
  Sampler sampler_;
  SensorConfig config_{};          // active (applied to the chip)
  SensorConfig pending_config_{};  // being applied
  SensorPhase sensor_phase_ = SensorPhase::kConfiguring;
  Bno055Driver::Failure sensor_failure_ = Bno055Driver::Failure::kNone;
  bool configure_pending_ = false;  // a Configure request waits for the driver
  std::uint16_t configure_request_id_ = 0;
  std::uint32_t sensor_check_tick_ = 0;  // last idle check that the chip answers
  bool quiet_reprobe_ = false;           // a periodic re-probe of a lost chip (not counted)
  std::uint32_t sensor_errors_ = 0;      // main-context failures (probe, configure, check)

  // this poll
  std::uint32_t now_ = 0;
  bool skipped_for_slack_ = false;
  std::uint64_t rx_time_us_ = 0;  // when the request being handled was decoded

  // 64-bit module clock (main context only)
  std::uint32_t clock_last_ = 0;
  std::uint32_t clock_high_ = 0;

  // storage
  StoragePhase storage_phase_ = StoragePhase::kUnavailable;
  std::uint16_t scan_index_ = 0;
  int recover_index_ = -1;
  std::uint32_t recover_pos_ = 0;
  std::uint32_t recover_crc_ = 0;
  std::uint32_t recover_valid_end_ = 0;  // end of the last valid block scanned
  std::uint32_t recover_valid_crc_ = 0;  // CRC-32C of the bytes before it (§3.10)
  std::optional<rec::RecordingReader> recover_reader_;
  std::uint64_t free_bytes_ = 0;
  bool storage_full_ = false;
  bool storage_failed_ = false;  // the last write or sync failed
  std::uint32_t storage_errors_ = 0;
  RecordingTable table_;

  // recording
  RecPhase rec_phase_ = RecPhase::kIdle;
  std::uint32_t rec_number_ = 0;  // file number of the active (or last) recording; 0: none
  RecordingName last_name_;
  rec::RecordingHeader header_{};
  std::uint64_t rec_start_us_ = 0;
  std::uint64_t rec_end_us_ = 0;  // 0: no duration
  bool sampler_end_set_ = false;
  std::uint32_t stored_bytes_ = 0;  // appended to the card
  std::uint32_t stored_crc_ = 0;    // CRC-32C of those bytes: the file check value (§3.10)
  std::uint32_t synced_bytes_ = 0;
  std::uint32_t last_sync_tick_ = 0;
  bool stop_pending_ = false;  // a Stop request waits for the file to close
  std::uint16_t stop_request_id_ = 0;
  rec::WriterStats final_stats_{};     // of the last closed recording
  std::uint32_t missed_at_start_ = 0;  // sampler counters when the recording started
  std::uint32_t failed_at_start_ = 0;
  std::uint32_t frozen_sampler_drops_ = 0;  // of the last recording
  std::uint32_t frozen_elapsed_ms_ = 0;
  std::array<std::uint8_t, kWriterSlots * rec::kBlockSize> pool_{};
  rec::RecordingWriter writer_;

  // link
  std::array<std::uint8_t, kRxFrameSize> rx_frame_{};
  FrameDecoder decoder_;
  std::array<std::uint8_t, kRxChunkSize> rx_chunk_{};
  std::size_t rx_pos_ = 0;
  std::size_t rx_len_ = 0;
  std::array<std::uint8_t, kTxBufferSize> tx_{};
  std::size_t tx_used_ = 0;
  ResponseCache cache_;
  std::uint32_t session_ = 0;   // the host session nonce (Identify); 0: none since boot
  RequestKey request_key_{};    // of the request being handled
  RequestKey configure_key_{};  // of the pending Configure / Stop (their answers are deferred)
  std::uint32_t configure_session_ = 0;
  RequestKey stop_key_{};
  std::uint32_t stop_session_ = 0;
  bool rx_link_maybe_more_ = false;  // the last link read filled rx_chunk_
  std::uint32_t tx_overflows_ = 0;

  // downloads
  std::array<ReadJob, kMaxReadJobs> jobs_{};
  std::size_t job_count_ = 0;
  std::array<std::uint8_t, kMaxBlockDataSize> block_{};

  // live stream
  bool stream_on_ = false;
  std::uint16_t stream_request_id_ = 0;
  std::uint32_t stream_sequence_ = 0;
  std::uint64_t stream_end_us_ = 0;  // 0: until stopped
  std::uint32_t stream_last_flush_ = 0;
  std::array<std::uint8_t, kMaxStreamRecordBytes> stream_payload_{};
};

}  // namespace imurig::fw
