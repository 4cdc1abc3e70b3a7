// Compact, lossless blobs for per-sample series: the truth of a run (truth.series) and an
// estimator's output (estimates.series). Every double is stored bit for bit, so an analysis
// re-run from the database sees exactly the values the first one saw.
//
// Layout (all integers little-endian, doubles IEEE 754 binary64 little-endian), column-wise so
// each column is contiguous (and compresses well should anyone gzip an export):
//
//   offset 0   4 bytes  magic: "IMTS" (truth series) or "IMES" (estimate series)
//          4   u16      encoding version, 1
//          6   u16      flags; truth: bit 0 = a gyro-bias column follows; estimates: 0
//          8   u32      n, the number of samples
//         12   n varints  t_ns as deltas: t[0] − 0, t[i] − t[i−1], each zigzag-encoded
//                       (0,−1,1,−2… → 0,1,2,3…) then LEB128 (7 bits a byte, low first, high bit =
//                       more); a 10 ms step is 4 bytes
//   truth:     w[n], x[n], y[n], z[n] (q_wb, f64), table_rate_rad_s[n] (f64),
//              in_motion bitset (⌈n/8⌉ bytes, sample i = bit i%8 of byte i/8),
//              if flags bit 0: bias-present bitset (⌈n/8⌉ bytes), bias_x[n], bias_y[n],
//              bias_z[n] (rad/s, f64; 0 where absent)
//   estimates: w[n], x[n], y[n], z[n] (f64), bias_x[n], bias_y[n], bias_z[n] (f64),
//              flags[n] (u32)
//
// Nothing follows the last column. Sizes: truth ≈ 44 B per sample (68 with the bias), estimates
// ≈ 64 B per sample; a 10-minute run at 100 Hz is 60,000 samples.
#pragma once

#include <cstdint>
#include <span>
#include <vector>

#include "estimators/metrics.hpp"
#include "estimators/replay.hpp"

namespace imurig::db {

inline constexpr std::uint16_t kSeriesEncodingVersion = 1;

std::vector<std::uint8_t> encode_truth_series(std::span<const est::TruthSample> series);
/// Throws std::invalid_argument naming what is wrong (magic, version, truncation, trailing bytes).
std::vector<est::TruthSample> decode_truth_series(std::span<const std::uint8_t> blob);

std::vector<std::uint8_t> encode_estimate_series(std::span<const est::EstimateSample> series);
std::vector<est::EstimateSample> decode_estimate_series(std::span<const std::uint8_t> blob);

}  // namespace imurig::db
