// Fuzz target for the recording CSV parser (docs/development.md, "Test policy": a fuzz target for
// every parser).
// Arbitrary bytes go to parse_recording_csv. The only accepted failure is std::runtime_error
// (the parser's error channel); any other exception, a crash or a sanitizer report is a finding.
// When the input parses, the result must satisfy the format's guarantees, and writing it and
// parsing it again must give the same recording bit for bit (round-trip property).
#include <cstddef>
#include <cstdint>
#include <cstdlib>
#include <cstring>
#include <stdexcept>
#include <string>
#include <string_view>

#include "estimators/recording.hpp"
#include "rig/io/recording_csv.hpp"

namespace {

void require(bool condition) {
  if (!condition) std::abort();  // a finding: libFuzzer reports the input
}

void check_stream(const std::vector<imurig::TriadSample>& samples) {
  for (std::size_t i = 0; i < samples.size(); ++i) {
    require(samples[i].v.allFinite());
    if (i > 0) require(samples[i].t_ns > samples[i - 1].t_ns);
  }
}

bool same_stream(const std::vector<imurig::TriadSample>& a,
                 const std::vector<imurig::TriadSample>& b) {
  if (a.size() != b.size()) return false;
  for (std::size_t i = 0; i < a.size(); ++i) {
    if (a[i].t_ns != b[i].t_ns) return false;
    if (std::memcmp(a[i].v.data(), b[i].v.data(), 3 * sizeof(double)) != 0) return false;
  }
  return true;
}

}  // namespace

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  const std::string_view text(reinterpret_cast<const char*>(data), size);
  imurig::ImuRecording rec;
  try {
    rec = imurig::io::parse_recording_csv(text, "fuzz.csv");
  } catch (const std::runtime_error& e) {
    require(std::strncmp(e.what(), "fuzz.csv:", 9) == 0);  // every message names the source
    return 0;
  }
  check_stream(rec.gyr);
  check_stream(rec.acc);
  check_stream(rec.mag);
  const std::string written = imurig::io::format_recording_csv(rec);
  const imurig::ImuRecording back = imurig::io::parse_recording_csv(written, "round-trip.csv");
  require(same_stream(rec.gyr, back.gyr));
  require(same_stream(rec.acc, back.acc));
  require(same_stream(rec.mag, back.mag));
  return 0;
}
