#include "rig/analysis/recorded_samples.hpp"

#include <stdexcept>
#include <string>

#include "rig/analysis/pipeline.hpp"
#include "rig/io/recording_csv.hpp"

namespace imurig::analysis {

bool is_samples_csv(const db::RecordingRecord& recording) {
  const nlohmann::json& s = recording.decode_summary;
  return s.is_object() && s.contains("format") && s.at("format").is_string() &&
         s.at("format").get<std::string>() == kSamplesCsvFormat;
}

module::DecodedRecording decode_stored_recording(const db::RecordingRecord& recording,
                                                 std::string_view who) {
  if (recording.pruned) {
    throw PipelineError(std::string(who) +
                        ": its recording bytes were pruned; it cannot be re-analysed");
  }
  module::DecodedRecording decoded;
  if (is_samples_csv(recording)) {
    const std::string_view text(reinterpret_cast<const char*>(recording.bytes.data()),
                                recording.bytes.size());
    try {
      decoded.imu = io::parse_recording_csv(text, recording.file_name);
    } catch (const std::runtime_error& e) {
      throw PipelineError(std::string(who) +
                          ": the stored samples CSV does not parse: " + e.what());
    }
    fw::rec::ReadReport& r = decoded.report;
    r.file = fw::rec::FileStatus::kOk;
    r.closed = true;
    r.imu_records = static_cast<std::uint32_t>(decoded.imu.gyr.size());
    r.mag_records = static_cast<std::uint32_t>(decoded.imu.mag.size());
  } else {
    module::decode_recording(recording.bytes, decoded);
  }
  if (!decoded.has_header() || decoded.imu.gyr.empty()) {
    throw PipelineError(std::string(who) + ": the recording does not decode to samples (" +
                        module::describe(decoded.report) + ")");
  }
  return decoded;
}

}  // namespace imurig::analysis
