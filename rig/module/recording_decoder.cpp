#include "rig/module/recording_decoder.hpp"

#include <sys/mman.h>
#include <unistd.h>

#include <fmt/format.h>

#include <cstdint>
#include <vector>

#include "firmware-protocol/sensor_config.hpp"

namespace imurig::module {
namespace {

using namespace imurig::fw::rec;

constexpr std::int64_t kNsPerUs = 1000;

Vec3 to_vec(const Triad& t, double (fw::SiScale::*convert)(std::int16_t) const,
            const fw::SiScale& s) {
  return Vec3((s.*convert)(t[0]), (s.*convert)(t[1]), (s.*convert)(t[2]));
}

// Fresh memory is mapped page by page as the decoder first writes it, one page fault per 4 KiB;
// on a virtual machine every fault leaves the guest, and on the build machine (a Firecracker VM)
// a 10-minute recording's ~4.7 MB of samples cost more in faults than the decoding itself
// (tests/bench/bench_protocol.cpp). One madvise(MADV_POPULATE_WRITE) (Linux 5.14) maps the
// reserved range at once; where the kernel lacks it the call fails and the pages fault in as
// before. Small vectors are left alone: the call would cost more than it saves.
template <typename T>
void populate_reserved(std::vector<T>& v) {
#ifdef MADV_POPULATE_WRITE
  constexpr std::size_t kMinBytes = 256 * 1024;
  const std::size_t bytes = (v.capacity() - v.size()) * sizeof(T);
  if (bytes < kMinBytes) return;
  static const std::size_t page = static_cast<std::size_t>(::sysconf(_SC_PAGESIZE));
  const auto first = reinterpret_cast<std::uintptr_t>(v.data() + v.size());
  const std::uintptr_t begin = (first + page - 1) / page * page;
  const std::uintptr_t end = (first + bytes) / page * page;
  if (end > begin) {
    (void)::madvise(reinterpret_cast<void*>(begin), end - begin, MADV_POPULATE_WRITE);
  }
#else
  (void)v;
#endif
}

class Collector final : public RecordVisitor {
 public:
  explicit Collector(DecodedRecording& out, std::size_t file_size)
      : out_(out), file_size_(file_size) {}

  void on_header(const RecordingHeader& header) override {
    out_.header = header;
    scale_ = fw::si_scale(header.config);
    // Reserve from the file size: at most one IMU record per 18 bytes of data.
    const std::size_t imu_max = file_size_ / (kRecordHeaderSize + kImuPayloadSize);
    out_.imu.gyr.reserve(imu_max);
    out_.imu.acc.reserve(imu_max);
    if (header.config.mag_period_us != 0) {
      const double ratio = static_cast<double>(header.config.imu_period_us) /
                           static_cast<double>(header.config.mag_period_us);
      out_.imu.mag.reserve(static_cast<std::size_t>(static_cast<double>(imu_max) * ratio) + 16);
    }
    populate_reserved(out_.imu.gyr);
    populate_reserved(out_.imu.acc);
    populate_reserved(out_.imu.mag);
  }
  void on_imu(const ImuRecord& r, std::int64_t t_us) override {
    const std::int64_t t_ns = t_us * kNsPerUs;
    out_.imu.gyr.push_back({t_ns, to_vec(r.gyr, &fw::SiScale::gyr, scale_)});
    out_.imu.acc.push_back({t_ns, to_vec(r.acc, &fw::SiScale::acc, scale_)});
  }
  void on_mag(const MagRecord& r, std::int64_t t_us) override {
    out_.imu.mag.push_back({t_us * kNsPerUs, to_vec(r.mag, &fw::SiScale::mag, scale_)});
  }
  void on_temperature(const TemperatureRecord& r, std::int64_t t_us) override {
    out_.temperature.push_back(
        {t_us * kNsPerUs, fw::temperature_celsius(r.counts, out_.header.config)});
  }
  void on_marker(const MarkerRecord& r, std::int64_t t_us) override {
    out_.markers.push_back({t_us * kNsPerUs, r.kind, r.value, r.host_time_ns});
  }
  void on_event(const EventRecord& r, std::int64_t t_us) override {
    out_.events.push_back({t_us * kNsPerUs, r.kind, r.count});
  }

 private:
  DecodedRecording& out_;
  std::size_t file_size_;
  fw::SiScale scale_{};
};

const char* to_text(FileStatus s) {
  switch (s) {
    case FileStatus::kOk:
      return "ok";
    case FileStatus::kNoHeader:
      return "no complete header block";
    case FileStatus::kBadHeaderBlock:
      return "header block corrupt";
    case FileStatus::kUnsupportedVersion:
      return "unsupported format version";
    case FileStatus::kBadHeader:
      return "header fields invalid";
  }
  return "?";
}

const char* to_text(BlockProblem p) {
  switch (p) {
    case BlockProblem::kNone:
      return "none";
    case BlockProblem::kBadMagic:
      return "bad magic";
    case BlockProblem::kBadCrc:
      return "bad CRC";
    case BlockProblem::kBadLength:
      return "bad data length";
    case BlockProblem::kBadSequence:
      return "wrong sequence number";
    case BlockProblem::kBadRecordingId:
      return "block of another recording";
    case BlockProblem::kAfterFinal:
      return "block after the final block";
    case BlockProblem::kNoHeader:
      return "no valid header";
  }
  return "?";
}

}  // namespace

void decode_recording(std::span<const std::uint8_t> file, DecodedRecording& out) {
  out.header = RecordingHeader{};
  out.imu.gyr.clear();
  out.imu.acc.clear();
  out.imu.mag.clear();
  out.temperature.clear();
  out.markers.clear();
  out.events.clear();
  Collector collector(out, file.size());
  out.report = read_recording(file, collector);
}

DecodedRecording decode_recording(std::span<const std::uint8_t> file) {
  DecodedRecording out;
  decode_recording(file, out);
  return out;
}

std::string describe(const ReadReport& r) {
  if (r.file != FileStatus::kOk) {
    return fmt::format("unreadable: {} ({} blocks, {} trailing bytes)", to_text(r.file), r.blocks,
                       r.trailing_bytes);
  }
  std::string text =
      fmt::format("{}: {} blocks, {} imu, {} mag, {} temperature, {} marker, {} event records",
                  r.complete() ? "complete" : "incomplete", r.blocks_ok, r.imu_records,
                  r.mag_records, r.temperature_records, r.marker_records, r.event_records);
  if (r.blocks_bad > 0) {
    text += fmt::format("; {} blocks skipped from block {} ({})", r.blocks_bad, r.first_bad_block,
                        to_text(r.first_problem));
  }
  if (r.trailing_bytes > 0)
    text += fmt::format("; {} trailing bytes of a cut block", r.trailing_bytes);
  if (!r.closed) text += "; not closed (recording interrupted)";
  if (r.malformed_records > 0) text += fmt::format("; {} malformed records", r.malformed_records);
  if (r.unknown_records > 0) text += fmt::format("; {} records of unknown type", r.unknown_records);
  if (r.dropped_imu_samples + r.dropped_mag_samples > 0) {
    text += fmt::format("; module dropped {} imu and {} mag samples", r.dropped_imu_samples,
                        r.dropped_mag_samples);
  }
  return text;
}

}  // namespace imurig::module
