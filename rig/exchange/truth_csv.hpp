// The truth CSV of an exported run (docs/exchange.md), read back by `rig import --truth`:
//
//   # imurig-truth {"flags":[],"max_deviation_deg":null,"method":"simulation","summary":{...}}
//   t_s,qw,qx,qy,qz,rate_rad_s,in_motion,bx,by,bz
//   12.5,0.0007,0.7071,-0.7071,0.0003,0,0,0.0012,-0.0004,0.0021
//
// - One row per truth sample (the pipeline needs one per gyro sample at the same t_s).
// - t_s: exact decimal seconds of the int64 ns time stamp on the module clock (the recording's
//   time base), up to 9 fractional digits; read back exactly.
// - qw..qz: q_wb, Hamilton, scalar first, body → NED world. rate_rad_s: |table rate| (rad/s);
//   in_motion: 0 or 1 (the truth's motion flag). bx..bz: true gyro bias (rad/s, sensor frame)
//   when known (simulation), else all three empty.
// - Numbers in shortest round-trip form, so write → read reproduces every sample bit for bit.
// - The optional first comment line "# imurig-truth {json}" carries the stored truth's method,
//   flags, max deviation and summary (its "b0_world_uT" is the frame the truth is expressed in,
//   which the pipeline uses as reference field). Other '#' lines and blank lines are ignored.
// Errors name the source and the 1-based line: "truth.csv:7: column 'qx': 'abc' is not a number".
#pragma once

#include <array>
#include <cstdint>
#include <optional>
#include <span>
#include <string>
#include <string_view>
#include <vector>

#include <nlohmann/json.hpp>

#include "estimators/metrics.hpp"

namespace imurig::exchange {

inline constexpr std::array<std::string_view, 10> kTruthColumns = {
    "t_s", "qw", "qx", "qy", "qz", "rate_rad_s", "in_motion", "bx", "by", "bz"};
inline constexpr std::string_view kTruthMetaPrefix = "# imurig-truth ";

struct TruthFile {
  std::vector<est::TruthSample> series;
  /// The "# imurig-truth" line's object ({} without one): method, flags, max_deviation_deg,
  /// summary.
  nlohmann::json meta = nlohmann::json::object();
};

std::string format_truth_csv(std::span<const est::TruthSample> series, const nlohmann::json& meta);

/// Throws std::runtime_error naming `source_name` and the line: a header that is not
/// kTruthColumns, a missing or extra column, a field that is not a finite number, in_motion not
/// 0/1, a partly filled bias, t_s not increasing, no rows, or a meta line that is not a JSON
/// object.
TruthFile parse_truth_csv(std::string_view text, std::string_view source_name);

/// Exact decimal seconds ("12.5", "-0.000000001") → ns; other forms (exponent, more than 9
/// fractional digits) are read as double and rounded to 1 ns. nullopt when not a number.
std::optional<std::int64_t> parse_time_s(std::string_view text);

}  // namespace imurig::exchange
