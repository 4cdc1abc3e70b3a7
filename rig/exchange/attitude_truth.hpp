// A truth CSV in the attitude layout, `t_s,qw,qx,qy,qz[,moving]` (BROAD's, and what `rig evaluate`
// reads; rig/analysis/orientation_scores.hpp), read by `rig import --truth` beside the exported
// truth.csv layout (truth_csv.hpp). The header decides which layout a file has.
//
// Unlike an exported truth, an attitude truth runs on its own clock (an optical system's frames):
// it is not matched sample by sample to the gyro but scored by nearest timestamp, as `rig
// estimate --truth` scores. Its rows become truth samples with t_ns, q_wb and in_motion (the
// moving flag, or 1 without the column); rows with a non-finite quaternion (occluded markers) are
// left out and counted. The stored truth's method is analysis::kAttitudeTruthMethod.
#pragma once

#include <filesystem>
#include <span>
#include <string_view>

#include "estimators/recording.hpp"
#include "rig/exchange/truth_csv.hpp"

namespace imurig::exchange {

/// True when the first line that is not blank or a '#' comment names the columns qw and t_s but
/// not rate_rad_s (the exported layout's).
bool is_attitude_truth_header(std::string_view text);

/// Reads `path` (attitude layout) for a recording whose gyro samples are `gyr`. meta gets
/// {"method": kAttitudeTruthMethod, "summary": {"layout": "attitude", "rows", "occluded_rows",
/// "has_moving", "moving_rows"}}. Throws std::runtime_error naming the file (and the line for a
/// malformed row), and when no finite row lies within the recording's time span.
TruthFile read_attitude_truth(const std::filesystem::path& path, std::span<const TriadSample> gyr);

}  // namespace imurig::exchange
