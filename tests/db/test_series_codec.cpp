// The truth and estimate blobs: bit-exact round trips (including NaN, ±0, ±inf and any int64
// timestamps) and clear errors on damaged blobs.
#include <gtest/gtest.h>

#include <bit>
#include <cstring>
#include <limits>

#include "db/series_codec.hpp"
#include "tests/db/db_test_support.hpp"

namespace imurig::db {
namespace {

std::uint64_t bit_pattern(double v) {
  return std::bit_cast<std::uint64_t>(v);
}

void expect_same(const est::TruthSample& a, const est::TruthSample& b, std::size_t i) {
  ASSERT_EQ(a.t_ns, b.t_ns) << i;
  EXPECT_EQ(bit_pattern(a.q_wb.w()), bit_pattern(b.q_wb.w())) << i;
  EXPECT_EQ(bit_pattern(a.q_wb.x()), bit_pattern(b.q_wb.x())) << i;
  EXPECT_EQ(bit_pattern(a.q_wb.y()), bit_pattern(b.q_wb.y())) << i;
  EXPECT_EQ(bit_pattern(a.q_wb.z()), bit_pattern(b.q_wb.z())) << i;
  EXPECT_EQ(bit_pattern(a.table_rate_rad_s), bit_pattern(b.table_rate_rad_s)) << i;
  EXPECT_EQ(a.in_motion, b.in_motion) << i;
  ASSERT_EQ(a.gyro_bias_rad_s.has_value(), b.gyro_bias_rad_s.has_value()) << i;
  if (a.gyro_bias_rad_s) {
    for (int k = 0; k < 3; ++k) {
      EXPECT_EQ(bit_pattern((*a.gyro_bias_rad_s)(k)), bit_pattern((*b.gyro_bias_rad_s)(k))) << i;
    }
  }
}

TEST(SeriesCodec, TruthRoundTripIsBitExact) {
  for (const bool bias : {false, true}) {
    const auto series = test::truth_series(6000, 270.0, bias);
    const auto blob = encode_truth_series(series);
    const auto back = decode_truth_series(blob);
    ASSERT_EQ(back.size(), series.size());
    for (std::size_t i = 0; i < series.size(); ++i) expect_same(series[i], back[i], i);
    // 4 bytes per 10 ms time step, 5 doubles, a motion bit (+ a presence bit and 3 doubles).
    const double per_sample = static_cast<double>(blob.size()) / 6000.0;
    EXPECT_NEAR(per_sample, bias ? 68.25 : 44.125, 0.01);
  }
}

TEST(SeriesCodec, SpecialValuesAndTimestampsSurvive) {
  std::vector<est::TruthSample> s(6);
  const double nan_payload = std::bit_cast<double>(std::uint64_t{0x7ff8000000000123});
  s[0].t_ns = std::numeric_limits<std::int64_t>::max();
  s[0].q_wb = Quat(-0.0, nan_payload, std::numeric_limits<double>::infinity(), -1e-310);
  s[1].t_ns = std::numeric_limits<std::int64_t>::min();  // a jump of −2^64 + 1
  s[1].gyro_bias_rad_s = Vec3(-0.0, 1e300, -std::numeric_limits<double>::infinity());
  s[2].t_ns = 0;
  s[3].t_ns = -5;  // backwards
  s[3].in_motion = true;
  s[4].t_ns = -5;  // repeated
  s[5].t_ns = 1;
  s[5].gyro_bias_rad_s = Vec3(1, 2, 3);  // bias known for some samples only
  const auto back = decode_truth_series(encode_truth_series(s));
  ASSERT_EQ(back.size(), s.size());
  for (std::size_t i = 0; i < s.size(); ++i) expect_same(s[i], back[i], i);
  EXPECT_TRUE(decode_truth_series(encode_truth_series({})).empty());
}

TEST(SeriesCodec, EstimateRoundTripIsBitExact) {
  auto series = test::estimate_series(5000);
  series[10].q_wb.x() = std::nan("");
  series[11].flags = 0xFFFFFFFFu;
  const auto blob = encode_estimate_series(series);
  const auto back = decode_estimate_series(blob);
  ASSERT_EQ(back.size(), series.size());
  for (std::size_t i = 0; i < series.size(); ++i) {
    ASSERT_EQ(back[i].t_ns, series[i].t_ns);
    EXPECT_EQ(std::memcmp(back[i].q_wb.coeffs().data(), series[i].q_wb.coeffs().data(),
                          4 * sizeof(double)),
              0);
    EXPECT_EQ(std::memcmp(back[i].gyro_bias.data(), series[i].gyro_bias.data(), 3 * sizeof(double)),
              0);
    EXPECT_EQ(back[i].flags, series[i].flags);
  }
  EXPECT_NEAR(static_cast<double>(blob.size()) / 5000.0, 64.0, 0.01);
}

TEST(SeriesCodec, DamagedBlobsAreRefusedWithTheReason) {
  const auto blob = encode_truth_series(test::truth_series(20));
  // Every truncation is detected.
  for (std::size_t len = 0; len < blob.size(); ++len) {
    EXPECT_THROW(decode_truth_series(std::span(blob).first(len)), std::invalid_argument) << len;
  }
  auto message = [](const std::vector<std::uint8_t>& b) {
    try {
      decode_truth_series(b);
    } catch (const std::invalid_argument& e) {
      return std::string(e.what());
    }
    return std::string("(accepted)");
  };
  auto trailing = blob;
  trailing.push_back(0);
  EXPECT_NE(message(trailing).find("1 trailing bytes"), std::string::npos) << message(trailing);
  auto magic = blob;
  magic[0] = 'X';
  EXPECT_NE(message(magic).find("bad magic"), std::string::npos);
  auto version = blob;
  version[4] = 9;
  EXPECT_NE(message(version).find("encoding version 9 unknown"), std::string::npos);
  auto huge = blob;
  huge[11] = 0x7f;  // count ~2^31 samples in a tiny blob
  EXPECT_NE(message(huge).find("truncated"), std::string::npos);
  // An estimate blob is not a truth blob.
  const auto est_blob = encode_estimate_series(test::estimate_series(3));
  EXPECT_NE(message(est_blob).find("bad magic"), std::string::npos);
}

}  // namespace
}  // namespace imurig::db
