// A stored recording (db::RecordingRecord) as the decoded samples the pipeline analyses
// (module::DecodedRecording). Two kinds of bytes are stored:
//  - a module recording file (.BIN, downloaded, simulated or imported from an SD card): decoded
//    by module::decode_recording;
//  - an imported samples CSV (rig/io/recording_csv.hpp layout, docs/exchange.md): marked by the
//    importer with decode_summary {"format": "imurig-samples-csv"} and parsed with
//    io::parse_recording_csv. Only DecodedRecording::imu is filled (a CSV has no header,
//    temperatures or markers; the pipeline uses the IMU samples only), and the report is set to
//    a closed, complete file of that many records so callers that check has_header() accept it.
// The decode_summary mark decides, not the file name: a CSV renamed .BIN is still a CSV.
#pragma once

#include <string>
#include <string_view>

#include "db/records.hpp"
#include "rig/module/recording_decoder.hpp"

namespace imurig::analysis {

/// decode_summary "format" of an imported samples CSV.
inline constexpr std::string_view kSamplesCsvFormat = "imurig-samples-csv";

/// True when the recording's bytes are a samples CSV (decode_summary format mark).
bool is_samples_csv(const db::RecordingRecord& recording);

/// The recording's samples. Throws PipelineError (rig/analysis/pipeline.hpp) naming `who` when
/// the bytes were pruned or do not decode to gyro samples (a CSV's parse error is included with
/// its line).
module::DecodedRecording decode_stored_recording(const db::RecordingRecord& recording,
                                                 std::string_view who);

}  // namespace imurig::analysis
