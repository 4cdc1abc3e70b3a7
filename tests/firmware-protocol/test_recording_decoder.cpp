// Host decoder: SI conversion from the header's configuration (bit-identical to rig/sim's
// decoding), module-clock nanosecond timestamps across the tick wrap, temperatures, markers,
// events, and the loss report of a truncated download.
#include <gtest/gtest.h>

#include <vector>

#include "estimators/types.hpp"
#include "firmware-protocol/bno055.hpp"
#include "rig/module/recording_decoder.hpp"
#include "tests/firmware-protocol/proto_test_util.hpp"

namespace imurig::module {
namespace {

using namespace fw::rec;
using fw::test::MemoryRecording;

std::vector<std::uint8_t> recording(const RecordingHeader& h, std::uint32_t n_imu,
                                    bool close = true) {
  MemoryRecording m(8);
  EXPECT_TRUE(m.writer().begin(h));
  const auto t0 = static_cast<std::uint32_t>(h.start_time_us);
  for (std::uint32_t k = 0; k < n_imu; ++k) {
    m.add(fw::test::sample_imu(t0, k));
    if (k % 4 == 2)
      m.add(MagRecord{t0 + k * 10'000u + 250u, {static_cast<std::int16_t>(k), -16, 800}});
    if (k % 100 == 0)
      m.add(TemperatureRecord{t0 + k * 10'000u + 300u, static_cast<std::int8_t>(k % 50)});
    if (k == 10)
      m.add(MarkerRecord{t0 + k * 10'000u + 400u, MarkerKind::kHostSync, 77, 123'456'789});
    if (k == 20) m.add(EventRecord{t0 + k * 10'000u + 500u, EventKind::kSensorReadError, 2});
  }
  if (close) m.finish();
  return m.file();
}

TEST(RecordingDecoder, ConvertsToSiExactlyLikeTheSimulator) {
  const RecordingHeader h = fw::test::sample_header();
  const auto file = recording(h, 1000);
  const DecodedRecording d = decode_recording(file);
  ASSERT_TRUE(d.has_header());
  ASSERT_TRUE(d.report.complete()) << describe(d.report);
  EXPECT_EQ(d.header, h);
  ASSERT_EQ(d.imu.gyr.size(), 1000u);
  ASSERT_EQ(d.imu.acc.size(), 1000u);
  ASSERT_EQ(d.imu.mag.size(), 250u);
  namespace reg = fw::bno055;
  for (std::uint32_t k = 0; k < 1000; ++k) {
    const ImuRecord r = fw::test::sample_imu(static_cast<std::uint32_t>(h.start_time_us), k);
    const Vec3 g(r.gyr[0], r.gyr[1], r.gyr[2]);
    const Vec3 a(r.acc[0], r.acc[1], r.acc[2]);
    // rig/sim/bno055_model.cpp decodes counts as c / kGyrLsbPerDps * kDegToRad, c / 100.
    ASSERT_EQ(d.imu.gyr[k].v, (g / reg::kGyrLsbPerDps * kDegToRad).eval()) << k;
    ASSERT_EQ(d.imu.acc[k].v, (a / reg::kAccLsbPerMps2).eval()) << k;
    ASSERT_EQ(d.imu.gyr[k].t_ns, static_cast<std::int64_t>(h.start_time_us + k * 10'000ull) * 1000);
    ASSERT_EQ(d.imu.acc[k].t_ns, d.imu.gyr[k].t_ns);
  }
  EXPECT_EQ(d.imu.mag[0].v, Vec3(2.0 / 16.0, -1.0, 50.0));
  ASSERT_EQ(d.temperature.size(), 10u);
  EXPECT_EQ(d.temperature[1].celsius, 0.0);  // k = 100: 100 % 50
  ASSERT_EQ(d.markers.size(), 1u);
  EXPECT_EQ(d.markers[0].value, 77u);
  EXPECT_EQ(d.markers[0].host_time_ns, 123'456'789);
  EXPECT_EQ(d.markers[0].t_ns, static_cast<std::int64_t>(h.start_time_us + 100'400) * 1000);
  ASSERT_EQ(d.events.size(), 1u);
  EXPECT_EQ(d.events[0].count, 2u);
}

TEST(RecordingDecoder, HonoursTheUnitSelectionOfTheHeader) {
  RecordingHeader h = fw::test::sample_header();
  h.config.unit_sel = fw::kUnitSelAccMg | fw::kUnitSelGyrRps | fw::kUnitSelTempF;
  MemoryRecording m;
  ASSERT_TRUE(m.writer().begin(h));
  m.add(ImuRecord{5'000'000, {900, -1800, 0}, {1000, 0, -500}});
  m.add(TemperatureRecord{5'000'001, 100});  // 50 °F (2 LSB per °F)
  m.finish();
  const DecodedRecording d = decode_recording(m.file());
  ASSERT_EQ(d.imu.gyr.size(), 1u);
  EXPECT_EQ(d.imu.gyr[0].v, Vec3(1.0, -2.0, 0.0));  // 900 LSB per rad/s
  EXPECT_NEAR(d.imu.acc[0].v.x(), 9.80665, 1e-12);  // 1000 mg
  EXPECT_NEAR(d.imu.acc[0].v.z(), -4.903325, 1e-12);
  ASSERT_EQ(d.temperature.size(), 1u);
  EXPECT_NEAR(d.temperature[0].celsius, 10.0, 1e-12);
}

TEST(RecordingDecoder, RecordingThatStartsTenSecondsBeforeTheTickWrapIsMonotonic) {
  const std::uint64_t start = (1ull << 32) - 10'000'000;              // 10 s before the first wrap
  const auto file = recording(fw::test::sample_header(start), 6000);  // 60 s
  const DecodedRecording d = decode_recording(file);
  ASSERT_TRUE(d.report.complete()) << describe(d.report);
  ASSERT_EQ(d.imu.gyr.size(), 6000u);
  for (std::size_t i = 1; i < d.imu.gyr.size(); ++i) {
    ASSERT_EQ(d.imu.gyr[i].t_ns - d.imu.gyr[i - 1].t_ns, 10'000'000) << i;
  }
  for (std::size_t i = 1; i < d.imu.mag.size(); ++i) {
    ASSERT_GT(d.imu.mag[i].t_ns, d.imu.mag[i - 1].t_ns) << i;
  }
  for (std::size_t i = 1; i < d.temperature.size(); ++i) {
    ASSERT_GT(d.temperature[i].t_ns, d.temperature[i - 1].t_ns) << i;
  }
  EXPECT_EQ(d.imu.gyr.back().t_ns, static_cast<std::int64_t>(start + 5999ull * 10'000) * 1000);
  EXPECT_GT(d.imu.gyr.back().t_ns, static_cast<std::int64_t>(1ull << 32) * 1000);
}

TEST(RecordingDecoder, TruncatedDownloadDecodesThePrefixAndSaysWhatWasLost) {
  const auto file = recording(fw::test::sample_header(), 2000);
  const DecodedRecording full = decode_recording(file);
  const std::size_t cut = file.size() - kBlockSize - 200;  // power loss in the middle of a block
  const DecodedRecording part = decode_recording(std::span(file).first(cut));
  ASSERT_TRUE(part.has_header());
  EXPECT_FALSE(part.report.complete());
  EXPECT_EQ(part.report.trailing_bytes, kBlockSize - 200);
  EXPECT_LT(part.imu.gyr.size(), full.imu.gyr.size());
  for (std::size_t i = 0; i < part.imu.gyr.size(); ++i) {
    ASSERT_EQ(part.imu.gyr[i].t_ns, full.imu.gyr[i].t_ns);
  }
  const std::string text = describe(part.report);
  EXPECT_NE(text.find("incomplete"), std::string::npos) << text;
  EXPECT_NE(text.find("312 trailing bytes"), std::string::npos) << text;
  EXPECT_NE(text.find("not closed"), std::string::npos) << text;
  EXPECT_EQ(describe(full.report).rfind("complete:", 0), 0u) << describe(full.report);

  const DecodedRecording nothing = decode_recording(std::span(file).first(100));
  EXPECT_FALSE(nothing.has_header());
  EXPECT_TRUE(nothing.imu.gyr.empty());
  EXPECT_EQ(describe(nothing.report).rfind("unreadable", 0), 0u);
}

}  // namespace
}  // namespace imurig::module
