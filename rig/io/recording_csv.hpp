// CSV exchange format for IMU recordings and estimator outputs (the `rig estimate` input/output).
//
// Recording format:
//   t_s,gx,gy,gz,ax,ay,az,mx,my,mz
//   0.00,0.0012,-0.0004,0.0021,0.02,-0.01,9.81,21.3,-3.1,40.2
//   0.01,0.0011,-0.0005,0.0020,0.03,-0.02,9.80,,,
// - The first line that is neither blank nor a comment is the header and must name exactly these
//   ten columns in this order. Units: t_s in s, g* in rad/s, a* in m/s² (specific force), m* in µT,
//   all in the sensor frame.
// - Each row is one time t_s. Each triad (g, a, m) is either all three fields set (a sample of
//   that sensor at t_s) or all three empty (no sample of that sensor on this row), so sensors with
//   different rates and clocks share one file. A row with all triads empty is allowed (ignored).
// - Per sensor, t_s must increase strictly from row to row.
// - t_s written as a plain decimal with up to 9 fractional digits is read exactly into integer
//   nanoseconds; other forms (exponents, more digits) are read as double and rounded to 1 ns.
// - Tolerated: \r\n line ends, whitespace around fields and at line ends, blank lines, comment
//   lines whose first non-blank character is '#', a UTF-8 byte-order mark.
// - Rejected with std::runtime_error naming file, 1-based line and column, e.g.
//   "rec.csv:17: column 'ay': 'abc' is not a number": a partially filled triad, a field that is not
//   a number, NaN or ±inf, a missing or extra column, a t_s not after the previous sample of the
//   same sensor, an empty file (no header), a header mismatch, a file with no data rows or no
//   samples at all.
//
// Estimates format (output only): t_s,qw,qx,qy,qz,bx,by,bz — time, attitude quaternion
// (Hamilton, scalar first, body → world; world NED or ENU), gyro bias in rad/s (sensor frame).
//
// Writers use the exact decimal time form and shortest round-trip floats (std::to_chars), so
// write → read reproduces a recording bit for bit.
#pragma once

#include <array>
#include <cstdint>
#include <filesystem>
#include <string>
#include <string_view>
#include <vector>

#include "estimators/recording.hpp"
#include "estimators/replay.hpp"

namespace imurig::io {

inline constexpr std::array<std::string_view, 10> kRecordingColumns = {
    "t_s", "gx", "gy", "gz", "ax", "ay", "az", "mx", "my", "mz"};
inline constexpr std::array<std::string_view, 8> kEstimateColumns = {"t_s", "qw", "qx", "qy",
                                                                     "qz",  "bx", "by", "bz"};

/// Parses recording CSV text; `source_name` prefixes every error message.
ImuRecording parse_recording_csv(std::string_view text, std::string_view source_name);

/// Reads and parses a recording CSV file (errors name the path as given).
ImuRecording read_recording_csv(const std::filesystem::path& path);

/// Recording as CSV text (one row per distinct timestamp). Throws std::invalid_argument when it
/// could not be read back: no samples at all, a sensor's timestamps not strictly increasing, or a
/// value not finite (naming the sensor and sample index).
std::string format_recording_csv(const ImuRecording& recording);

/// Writes format_recording_csv() to `path`. Throws std::runtime_error naming the path when the
/// file cannot be written, std::invalid_argument as format_recording_csv.
void write_recording_csv(const std::filesystem::path& path, const ImuRecording& recording);

/// World frame of written quaternions. kEnu writes q_enu_b = q_enu_ned ⊗ q_wb.
enum class OutputFrame { kNed, kEnu };

std::string format_estimates_csv(const std::vector<est::EstimateSample>& estimates,
                                 OutputFrame frame);

/// Writes t_s,qw,qx,qy,qz,bx,by,bz. Throws std::runtime_error naming the path on I/O failure.
void write_estimates_csv(const std::filesystem::path& path,
                         const std::vector<est::EstimateSample>& estimates, OutputFrame frame);

/// Appends t_ns as exact decimal seconds: integer part, then up to 9 fractional digits without
/// trailing zeros ("12", "0.01", "-1.000000001").
void append_time_s(std::string& out, std::int64_t t_ns);

}  // namespace imurig::io
