// Protocol benchmarks: wire efficiency of a download in full read-block responses (payload bytes /
// bytes on the wire, must be ≥ 97 %; PROTOCOL.md §2.4), and host-side decoding of a 10-minute
// recording (must be ≥ 100 MB/s into fresh memory; Google Benchmark prints bytes_per_second).
#include <benchmark/benchmark.h>

#include <sys/mman.h>

#include <cstdint>
#include <random>
#include <vector>

#include "firmware-protocol/frame_decoder.hpp"
#include "firmware-protocol/message_codec.hpp"
#include "firmware-protocol/recording_writer.hpp"
#include "rig/module/recording_decoder.hpp"

namespace {

using namespace imurig::fw;

/// A 10-minute recording at the paper's rates: 100 Hz gyro+acc, the 25 Hz magnetometer read at
/// 40 Hz (changed samples only), 1 Hz temperature; noisy counts around a resting sensor.
const std::vector<std::uint8_t>& ten_minute_recording() {
  static const std::vector<std::uint8_t> file = [] {
    std::vector<std::uint8_t> pool(8 * rec::kBlockSize);
    rec::RecordingWriter writer(pool);
    rec::RecordingHeader h;
    h.recording_id = 1;
    h.name.assign("bench-600s");
    h.start_time_us = (1ull << 32) - 60'000'000;  // crosses the tick wrap
    writer.begin(h);
    std::vector<std::uint8_t> out;
    auto drain = [&] {
      for (auto b = writer.front_block(); !b.empty(); b = writer.front_block()) {
        out.insert(out.end(), b.begin(), b.end());
        writer.pop_block();
      }
    };
    std::mt19937_64 rng(7);
    auto noise = [&](int centre, int spread) {
      return static_cast<std::int16_t>(centre + static_cast<int>(rng() % (2 * spread + 1)) -
                                       spread);
    };
    const auto t0 = static_cast<std::uint32_t>(h.start_time_us);
    for (std::uint32_t k = 0; k < 60'000; ++k) {
      const std::uint32_t t = t0 + k * 10'000u;
      writer.add(rec::ImuRecord{t,
                                {noise(3, 4), noise(-2, 4), noise(1, 4)},
                                {noise(2, 3), noise(-5, 3), noise(-981, 3)}});
      if (k % 5 == 1 || k % 5 == 3 || (k % 20 == 0)) {  // ~25 changed samples per second
        writer.add(rec::MagRecord{t + 400u, {noise(80, 5), noise(128, 5), noise(-296, 5)}});
      }
      if (k % 100 == 0) writer.add(rec::TemperatureRecord{t + 600u, 24});
      drain();
    }
    while (!writer.finish()) drain();
    drain();
    return out;
  }();
  return file;
}

void BM_WireEfficiencyFullBlocks(benchmark::State& state) {
  const auto& file = ten_minute_recording();
  const auto block = static_cast<std::size_t>(state.range(0));
  std::vector<std::uint8_t> wire(kMaxEncodedFrameSize);
  std::vector<std::uint8_t> req(64);
  const RecordingName name = *RecordingName::make("bench-600s");
  std::uint64_t payload = 0;
  std::uint64_t on_wire = 0;
  for (auto _ : state) {
    payload = 0;
    on_wire = 0;
    // Requests of 64 blocks each (host → module bytes count too, conservatively).
    const std::size_t range = 64 * block;
    for (std::size_t off = 0; off < file.size(); off += range) {
      on_wire += encode_message(
          ReadBlockRequest{name, static_cast<std::uint32_t>(off), static_cast<std::uint32_t>(range),
                           static_cast<std::uint16_t>(block)},
          1, req);
      for (std::size_t p = off; p < std::min(off + range, file.size()); p += block) {
        const std::size_t n = std::min(block, file.size() - p);
        on_wire += encode_read_block_frame(1, static_cast<std::uint32_t>(p),
                                           static_cast<std::uint32_t>(file.size()),
                                           std::span(file).subspan(p, n), wire);
        payload += n;
      }
    }
    benchmark::DoNotOptimize(on_wire);
  }
  state.SetBytesProcessed(static_cast<std::int64_t>(state.iterations() * on_wire));
  state.counters["efficiency_pct"] =
      100.0 * static_cast<double>(payload) / static_cast<double>(on_wire);
  state.counters["file_bytes"] = static_cast<double>(file.size());
}
BENCHMARK(BM_WireEfficiencyFullBlocks)
    ->Arg(4096)
    ->Arg(2048)
    ->Arg(1024)
    ->Arg(512)
    ->Unit(benchmark::kMillisecond);

void BM_DecodeRecording10min(benchmark::State& state) {
  const auto& file = ten_minute_recording();
  std::size_t samples = 0;
  for (auto _ : state) {
    const auto d = imurig::module::decode_recording(file);
    samples = d.imu.gyr.size();
    benchmark::DoNotOptimize(d.imu.gyr.data());
  }
  state.SetBytesProcessed(static_cast<std::int64_t>(state.iterations() * file.size()));
  state.counters["imu_samples"] = static_cast<double>(samples);
  state.counters["file_bytes"] = static_cast<double>(file.size());
}
BENCHMARK(BM_DecodeRecording10min)->Unit(benchmark::kMillisecond);

/// The same decode into reused vectors: the decoder's own cost, without the kernel's page faults
/// on fresh output memory (~4.7 MB of samples per 1.5 MB file). A caller decoding many files
/// (batch re-analysis) keeps one DecodedRecording and decodes into it.
void BM_DecodeRecording10minReusingStorage(benchmark::State& state) {
  const auto& file = ten_minute_recording();
  imurig::module::DecodedRecording d;
  imurig::module::decode_recording(file, d);
  for (auto _ : state) {
    imurig::module::decode_recording(file, d);
    benchmark::DoNotOptimize(d.imu.gyr.data());
  }
  state.SetBytesProcessed(static_cast<std::int64_t>(state.iterations() * file.size()));
}
BENCHMARK(BM_DecodeRecording10minReusingStorage)->Unit(benchmark::kMillisecond);

/// Measured on the shared 2-core machine at load average 10 (bytes_per_second from CPU time):
/// BM_DecodeRecording10min 119–133 MB/s, 93 MB/s with the populate call disabled (LD_PRELOAD of
/// a madvise that refuses MADV_POPULATE_WRITE, as an older kernel would); reusing storage
/// 490–507 MB/s; BM_FreshMemoryFirstTouch 365–386 MB/s page by page, 653 MB/s populated. The
/// decoder itself runs at ~500 MB/s: into fresh memory the faults bound it, and a caller that
/// decodes many files reuses one DecodedRecording.
///
/// What fresh memory costs on this machine, without any decoding: first writes to 5 MiB of
/// new anonymous memory, one byte per 4 KiB page (each a page fault), or mapped beforehand by
/// one madvise(MADV_POPULATE_WRITE) (populate:1), the call decode_recording makes for its
/// reserved sample vectors. On a virtual machine a fault exits to the hypervisor; the difference
/// between the two is the part of BM_DecodeRecording10min that the kernel bounds.
void BM_FreshMemoryFirstTouch(benchmark::State& state) {
  const std::size_t bytes = 5u << 20;
  const bool populate = state.range(0) != 0;
  for (auto _ : state) {
    void* p = ::mmap(nullptr, bytes, PROT_READ | PROT_WRITE, MAP_PRIVATE | MAP_ANONYMOUS, -1, 0);
    if (p == MAP_FAILED) {
      state.SkipWithError("mmap failed");
      break;
    }
    auto* bytes_at = static_cast<volatile char*>(p);
    if (populate) (void)::madvise(p, bytes, MADV_POPULATE_WRITE);
    for (std::size_t i = 0; i < bytes; i += 4096) bytes_at[i] = 1;
    ::munmap(p, bytes);
  }
  state.SetBytesProcessed(static_cast<std::int64_t>(state.iterations() * bytes));
}
BENCHMARK(BM_FreshMemoryFirstTouch)
    ->ArgName("populate")
    ->Arg(0)
    ->Arg(1)
    ->Unit(benchmark::kMillisecond);

void BM_FrameDecodeFullBlocks(benchmark::State& state) {
  const auto& file = ten_minute_recording();
  std::vector<std::uint8_t> stream;
  std::vector<std::uint8_t> wire(kMaxEncodedFrameSize);
  for (std::size_t p = 0; p < file.size(); p += kMaxBlockDataSize) {
    const std::size_t n = std::min(kMaxBlockDataSize, file.size() - p);
    const std::size_t w = encode_read_block_frame(1, static_cast<std::uint32_t>(p),
                                                  static_cast<std::uint32_t>(file.size()),
                                                  std::span(file).subspan(p, n), wire);
    stream.insert(stream.end(), wire.begin(), wire.begin() + static_cast<std::ptrdiff_t>(w));
  }
  StaticFrameDecoder<> decoder;
  for (auto _ : state) {
    std::span<const std::uint8_t> rest(stream);
    std::size_t frames = 0;
    while (!rest.empty()) {
      const auto r = decoder->feed(rest);
      frames += r.status == FrameStatus::kFrame;
      rest = rest.subspan(r.consumed);
    }
    benchmark::DoNotOptimize(frames);
  }
  state.SetBytesProcessed(static_cast<std::int64_t>(state.iterations() * stream.size()));
}
BENCHMARK(BM_FrameDecodeFullBlocks)->Unit(benchmark::kMillisecond);

}  // namespace
