// Host-side decoder of module recording files (firmware-protocol/recording_format.hpp): a whole
// downloaded file into timestamped SI samples, temperatures, markers and events, with the header
// and a report of what was lost. It wraps the freestanding streaming reader
// (fw::rec::RecordingReader), so host, simulator, fuzzer and firmware share one parser.
//
// Timestamps are int64 ns on the module clock: the 32-bit µs ticks extended to 64 bit from the
// header's start time (docs/conventions.md, "Units and time"), × 1000. SI conversion uses the
// header's configuration (fw::si_scale: UNIT_SEL, bno055.hpp LSB scaling), so it matches rig/sim
// bit for bit.
// Corrupt or truncated files are not exceptions: decode_recording returns what decoded and the
// report says what did not (the fuzz target relies on this).
#pragma once

#include <cstdint>
#include <span>
#include <string>
#include <vector>

#include "estimators/recording.hpp"
#include "firmware-protocol/recording_reader.hpp"

namespace imurig::module {

struct TemperatureSample {
  std::int64_t t_ns = 0;
  double celsius = 0.0;
};

struct RecordingMarker {
  std::int64_t t_ns = 0;  // module clock
  fw::rec::MarkerKind kind = fw::rec::MarkerKind::kHostSync;
  std::uint32_t value = 0;
  std::int64_t host_time_ns = 0;  // host clock of the same instant (host sync markers)
};

struct RecordingEvent {
  std::int64_t t_ns = 0;
  fw::rec::EventKind kind = fw::rec::EventKind::kImuSamplesDropped;
  std::uint32_t count = 0;
};

struct DecodedRecording {
  fw::rec::RecordingHeader header;  // valid if report.file == FileStatus::kOk
  ImuRecording imu;                 // gyr rad/s, acc m/s² (specific force), mag µT
  std::vector<TemperatureSample> temperature;
  std::vector<RecordingMarker> markers;
  std::vector<RecordingEvent> events;
  fw::rec::ReadReport report;

  bool has_header() const { return report.file == fw::rec::FileStatus::kOk; }
};

/// Decodes a whole recording file. Never throws on malformed content.
DecodedRecording decode_recording(std::span<const std::uint8_t> file);

/// Same into `out`, reusing its vectors' storage (batch re-analysis decodes many files without
/// fresh allocations; with fresh memory the kernel's page faults cost as much as the decoding).
void decode_recording(std::span<const std::uint8_t> file, DecodedRecording& out);

/// One line for logs and CLI output: "complete: 600.00 s, 60000 imu, …" or what was lost
/// ("truncated: 3 blocks bad from block 118 (bad CRC), 200 trailing bytes, not closed").
std::string describe(const fw::rec::ReadReport& report);

}  // namespace imurig::module
