// Fuzz target for the recording file decoder (host wrapper over the freestanding streaming
// reader). Arbitrary bytes are a "downloaded file". Findings: a crash, a sanitizer report, or a
// broken property:
//   - the report accounts for every byte: blocks = size / 512, trailing = size % 512,
//     blocks_ok + blocks_bad = blocks, and the sample vectors match the record counts;
//   - decoded values are finite and the streaming reader gives the same result for any split;
//   - rewriting the decoded records with the real RecordingWriter and decoding that file again
//     gives the same samples bit for bit (the writer and reader agree on everything they share).
#include <cstddef>
#include <cstdint>
#include <cstdlib>
#include <cstring>
#include <span>
#include <vector>

#include "firmware-protocol/recording_reader.hpp"
#include "firmware-protocol/recording_writer.hpp"
#include "rig/module/recording_decoder.hpp"

namespace {

using namespace imurig::fw::rec;

void require(bool condition) {
  if (!condition) std::abort();
}

/// Writes every record it is shown into a new file through RecordingWriter.
class Rewriter final : public RecordVisitor {
 public:
  Rewriter() : pool_(4 * kBlockSize), writer_(pool_) {}

  void on_header(const RecordingHeader& h) override {
    require(writer_.begin(h));
    drain();
  }
  void on_imu(const ImuRecord& r, std::int64_t) override { add(r); }
  void on_mag(const MagRecord& r, std::int64_t) override { add(r); }
  void on_temperature(const TemperatureRecord& r, std::int64_t) override { add(r); }
  void on_marker(const MarkerRecord& r, std::int64_t) override { add(r); }
  void on_event(const EventRecord& r, std::int64_t) override { add(r); }

  const std::vector<std::uint8_t>& finish() {
    if (writer_.active()) {
      while (!writer_.finish()) drain();
      drain();
    }
    return file_;
  }

 private:
  template <class R>
  void add(const R& r) {
    require(writer_.add(r));
    drain();
  }
  void drain() {
    for (auto b = writer_.front_block(); !b.empty(); b = writer_.front_block()) {
      file_.insert(file_.end(), b.begin(), b.end());
      writer_.pop_block();
    }
  }

  std::vector<std::uint8_t> pool_;
  RecordingWriter writer_;
  std::vector<std::uint8_t> file_;
};

bool same(const std::vector<imurig::TriadSample>& a, const std::vector<imurig::TriadSample>& b) {
  if (a.size() != b.size()) return false;
  for (std::size_t i = 0; i < a.size(); ++i) {
    if (a[i].t_ns != b[i].t_ns) return false;
    if (std::memcmp(a[i].v.data(), b[i].v.data(), 3 * sizeof(double)) != 0) return false;
  }
  return true;
}

void check_finite(const std::vector<imurig::TriadSample>& v) {
  for (const auto& s : v) require(s.v.allFinite());
}

}  // namespace

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  const std::span<const std::uint8_t> file(data, size);
  const imurig::module::DecodedRecording d = imurig::module::decode_recording(file);
  const ReadReport& r = d.report;
  require(r.blocks == size / kBlockSize);
  require(r.trailing_bytes == size % kBlockSize);
  require(r.blocks_ok + r.blocks_bad == r.blocks);
  require(d.imu.gyr.size() == r.imu_records && d.imu.acc.size() == r.imu_records);
  require(d.imu.mag.size() == r.mag_records);
  require(d.temperature.size() == r.temperature_records);
  require(d.markers.size() == r.marker_records && d.events.size() == r.event_records);
  if (!d.has_header()) require(r.imu_records == 0 && r.blocks_ok == 0);
  check_finite(d.imu.gyr);
  check_finite(d.imu.acc);
  check_finite(d.imu.mag);
  (void)imurig::module::describe(r);

  // Any split: the streaming reader must agree with the whole-buffer decode.
  struct Counter final : RecordVisitor {
    std::size_t imu = 0;
    std::int64_t last_t = 0;
    void on_imu(const ImuRecord&, std::int64_t t) override {
      ++imu;
      last_t = t;
    }
  } counter;
  RecordingReader reader(counter);
  const std::size_t step = size > 0 ? 1 + data[size - 1] * 3u : 1;
  for (std::size_t pos = 0; pos < size; pos += step) {
    reader.feed(file.subspan(pos, std::min(step, size - pos)));
  }
  const ReadReport& split = reader.finish();
  require(split.blocks_ok == r.blocks_ok && split.imu_records == r.imu_records);
  require(counter.imu == d.imu.gyr.size());
  if (counter.imu > 0) require(counter.last_t * 1000 == d.imu.gyr.back().t_ns);

  // Rewrite and decode again.
  if (d.has_header()) {
    Rewriter rewriter;
    read_recording(file, rewriter);
    const std::vector<std::uint8_t>& copy = rewriter.finish();
    const imurig::module::DecodedRecording again = imurig::module::decode_recording(copy);
    require(again.report.complete());
    require(again.header == d.header);
    require(same(again.imu.gyr, d.imu.gyr));
    require(same(again.imu.acc, d.imu.acc));
    require(same(again.imu.mag, d.imu.mag));
    require(again.markers.size() == d.markers.size());
    require(again.events.size() == d.events.size());
  }
  return 0;
}
