#include "rig/io/recording_csv.hpp"

#include <gtest/gtest.h>

#include <charconv>
#include <cmath>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <limits>
#include <stdexcept>
#include <string>

#include "estimators/quaternion.hpp"
#include "rig/io/float_format.hpp"
#include "rig/sim/normal.hpp"

namespace imurig::io {
namespace {

constexpr std::int64_t kMs = 1'000'000;
const std::string kHeader = "t_s,gx,gy,gz,ax,ay,az,mx,my,mz\n";

// Bitwise equality of two recordings (memcmp of the doubles, so −0 ≠ 0 and every ulp counts).
void expect_bit_identical(const ImuRecording& a, const ImuRecording& b) {
  const std::vector<TriadSample>* sa[3] = {&a.gyr, &a.acc, &a.mag};
  const std::vector<TriadSample>* sb[3] = {&b.gyr, &b.acc, &b.mag};
  for (int s = 0; s < 3; ++s) {
    ASSERT_EQ(sa[s]->size(), sb[s]->size()) << "stream " << s;
    for (std::size_t i = 0; i < sa[s]->size(); ++i) {
      ASSERT_EQ((*sa[s])[i].t_ns, (*sb[s])[i].t_ns) << "stream " << s << " sample " << i;
      ASSERT_EQ(std::memcmp((*sa[s])[i].v.data(), (*sb[s])[i].v.data(), 3 * sizeof(double)), 0)
          << "stream " << s << " sample " << i;
    }
  }
}

// 1000 Hz gyro and accelerometer with ±0.2 ms jitter and two gaps, a 25 Hz magnetometer on its
// own clock, values with full 53-bit mantissas and a few awkward ones.
ImuRecording jittered_recording() {
  sim::NormalGenerator rng(5);
  ImuRecording rec;
  std::int64_t t = 123'456'789;
  for (int k = 0; k < 20'000; ++k) {
    if (k == 5000) t += 700 * kMs;  // a gap of 0.7 s
    if (k == 12'000) t += 3 * kMs;  // a short one
    rec.gyr.push_back({t, Vec3(rng.normal(0, 1), rng.normal(0, 1e-3), rng.normal(0, 1e5))});
    if (k % 7 != 3) {  // the accelerometer misses some rows and runs 13 µs late
      rec.acc.push_back({t + 13'000, Vec3(rng.normal(0, 1), rng.normal(0, 1), -9.81)});
    }
    t += kMs + static_cast<std::int64_t>((rng.uniform() - 0.5) * 0.4 * kMs);
  }
  for (std::int64_t tm = 1; tm < t; tm += 40 * kMs + 17) {
    rec.mag.push_back({tm, Vec3(rng.normal(20, 5), rng.normal(0, 5), rng.normal(40, 5))});
  }
  rec.gyr[1].v =
      Vec3(-0.0, std::numeric_limits<double>::denorm_min(), std::numeric_limits<double>::max());
  rec.gyr[2].v = Vec3(std::numeric_limits<double>::lowest(), 1e-300, 0.1);
  return rec;
}

TEST(RecordingCsv, RoundTripIsBitExact) {
  const ImuRecording rec = jittered_recording();
  const std::string text = format_recording_csv(rec);
  const ImuRecording back = parse_recording_csv(text, "mem.csv");
  expect_bit_identical(rec, back);
  // And formatting again reproduces the text byte for byte.
  EXPECT_EQ(format_recording_csv(back), text);

  const std::filesystem::path path =
      std::filesystem::path(::testing::TempDir()) / "imurig_recording_round_trip.csv";
  write_recording_csv(path, rec);
  expect_bit_identical(rec, read_recording_csv(path));
  std::filesystem::remove(path);
}

TEST(RecordingCsv, TimesAreExactNanoseconds) {
  std::string out;
  append_time_s(out, 0);
  out += ' ';
  append_time_s(out, 10'000'000);
  out += ' ';
  append_time_s(out, -1'000'000'001);
  out += ' ';
  append_time_s(out, std::numeric_limits<std::int64_t>::max());
  out += ' ';
  append_time_s(out, std::numeric_limits<std::int64_t>::min() + 1);
  EXPECT_EQ(out, "0 0.01 -1.000000001 9223372036.854775807 -9223372036.854775807");

  const ImuRecording rec = parse_recording_csv(kHeader +
                                                   "0.01,1,2,3,,,,,,\n"
                                                   "9223372036.854775807,1,2,3,,,,,,\n",
                                               "t.csv");
  ASSERT_EQ(rec.gyr.size(), 2u);
  EXPECT_EQ(rec.gyr[0].t_ns, 10'000'000);
  EXPECT_EQ(rec.gyr[1].t_ns, std::numeric_limits<std::int64_t>::max());

  // Other spellings of a time: exponent, more than 9 digits, leading '+', no integer part.
  const ImuRecording other = parse_recording_csv(kHeader +
                                                     "-.5,1,2,3,,,,,,\n"
                                                     "1.5e-3,1,2,3,,,,,,\n"
                                                     "+0.0020000000004,1,2,3,,,,,,\n"
                                                     "3.,1,2,3,,,,,,\n",
                                                 "t.csv");
  ASSERT_EQ(other.gyr.size(), 4u);
  EXPECT_EQ(other.gyr[0].t_ns, -500'000'000);
  EXPECT_EQ(other.gyr[1].t_ns, 1'500'000);
  EXPECT_EQ(other.gyr[2].t_ns, 2'000'000);
  EXPECT_EQ(other.gyr[3].t_ns, 3'000'000'000);
}

TEST(RecordingCsv, SparseTriadsAndFilesWithoutMagnetometer) {
  const ImuRecording rec = parse_recording_csv(kHeader +
                                                   "0.000,0.1,0.2,0.3,1,2,3,,,\n"
                                                   "0.005,,,,,,,20,0,40\n"
                                                   "0.010,0.1,0.2,0.3,,,,,,\n"
                                                   "0.011,,,,,,,,,\n"  // nothing: ignored
                                                   "0.012,,,,1,2,3,,,\n",
                                               "sparse.csv");
  EXPECT_EQ(rec.gyr.size(), 2u);
  EXPECT_EQ(rec.acc.size(), 2u);
  ASSERT_EQ(rec.mag.size(), 1u);
  EXPECT_EQ(rec.mag[0].t_ns, 5 * kMs);
  EXPECT_EQ(rec.mag[0].v, Vec3(20, 0, 40));
  EXPECT_EQ(rec.acc[1].t_ns, 12 * kMs);

  ImuRecording no_mag = jittered_recording();
  no_mag.mag.clear();
  const std::string text = format_recording_csv(no_mag);
  const ImuRecording back = parse_recording_csv(text, "nomag.csv");
  EXPECT_FALSE(back.has_magnetometer());
  expect_bit_identical(no_mag, back);
}

TEST(RecordingCsv, ToleratesCrLfBomCommentsBlankLinesAndWhitespace) {
  const std::string text =
      "\xEF\xBB\xBF# recorded on the bench\r\n"
      "\r\n"
      " t_s , gx,gy,gz,ax,ay,az,mx,my,mz \r\n"
      "   # a comment after the header\r\n"
      "0.01, 1.5 ,\t-2,3e-1,,,,,,   \r\n"
      "\r\n"
      "0.02,1,2,3,+4,5,6,7,8,9\t\r\n";
  const ImuRecording rec = parse_recording_csv(text, "crlf.csv");
  ASSERT_EQ(rec.gyr.size(), 2u);
  EXPECT_EQ(rec.gyr[0].v, Vec3(1.5, -2, 0.3));
  ASSERT_EQ(rec.acc.size(), 1u);
  EXPECT_EQ(rec.acc[0].v, Vec3(4, 5, 6));
  EXPECT_EQ(rec.mag[0].v, Vec3(7, 8, 9));
}

// Parses `text` and expects a std::runtime_error whose message is exactly `message`.
void expect_error(const std::string& text, const std::string& message) {
  try {
    parse_recording_csv(text, "rec.csv");
    ADD_FAILURE() << "parsed without error, expected: " << message;
  } catch (const std::runtime_error& e) {
    EXPECT_EQ(std::string(e.what()), message);
  }
}

TEST(RecordingCsv, EveryErrorNamesFileLineAndColumn) {
  const std::string ok = "0.00,1,2,3,4,5,6,7,8,9\n";
  expect_error(kHeader + ok + "0.01,1,2,3,4,abc,6,,,\n",
               "rec.csv:3: column 'ay': 'abc' is not a number");
  expect_error(kHeader + "0.01,1,2,3,4,5,6,7,8,1.5x\n",
               "rec.csv:2: column 'mz': '1.5x' is not a number");
  expect_error(kHeader + "0.01,1,2,3,4,5,6,7,8,++1\n",
               "rec.csv:2: column 'mz': '++1' is not a number");
  expect_error(kHeader + "0.01,nan,2,3,,,,,,\n", "rec.csv:2: column 'gx': 'nan' is not finite");
  expect_error(kHeader + "0.01,1,-inf,3,,,,,,\n", "rec.csv:2: column 'gy': '-inf' is not finite");
  expect_error(kHeader + "0.01,1,2,1e999,,,,,,\n",
               "rec.csv:2: column 'gz': '1e999' is out of range");
  expect_error(kHeader + "0.01,1,2,3,4,,6,,,\n",
               "rec.csv:2: column 'ay': empty while 'ax' is set (a triad is all three fields or "
               "none)");
  expect_error(kHeader + "0.01,,,,,,,7,,\n",
               "rec.csv:2: column 'my': empty while 'mx' is set (a triad is all three fields or "
               "none)");
  expect_error(kHeader + "0.01,1,2,3,4,5,6,7,8\n",
               "rec.csv:2: column 'mz': missing (the line has 9 columns, expected 10)");
  expect_error(kHeader + "0.01,1,2,3,4,5,6,7,8,9,10\n",
               "rec.csv:2: extra column after 'mz' (the line has 11 columns, expected 10)");
  expect_error(kHeader + ",1,2,3,,,,,,\n",
               "rec.csv:2: column 't_s': empty (every row needs a time)");
  expect_error(kHeader + "1 s,1,2,3,,,,,,\n", "rec.csv:2: column 't_s': '1 s' is not a number");
  expect_error(kHeader + "1e10,1,2,3,,,,,,\n", "rec.csv:2: column 't_s': '1e10' is out of range");
  expect_error(kHeader + "99999999999,1,2,3,,,,,,\n",
               "rec.csv:2: column 't_s': '99999999999' is out of range");
  expect_error(kHeader + "# c\n" + ok + "0.00,1,2,3,,,,,,\n",
               "rec.csv:4: column 't_s': '0.00' is not after the previous gyro sample's time "
               "(line 3)");
  expect_error(kHeader + "0.02,,,,,,,1,2,3\n0.01,1,2,3,,,,1,2,3\n",
               "rec.csv:3: column 't_s': '0.01' is not after the previous magnetometer sample's "
               "time (line 2)");
  // The same time on different sensors' rows is fine, a repeated sensor is not.
  EXPECT_NO_THROW(parse_recording_csv(kHeader + "0.01,1,2,3,,,,,,\n0.01,,,,4,5,6,,,\n", "x"));
  expect_error("", "rec.csv: empty file (no header line t_s,gx,gy,gz,ax,ay,az,mx,my,mz)");
  expect_error("\xEF\xBB\xBF# only a comment\r\n\r\n",
               "rec.csv: empty file (no header line t_s,gx,gy,gz,ax,ay,az,mx,my,mz)");
  expect_error(kHeader, "rec.csv: no data rows after the header (line 1)");
  // Found by the fuzzer: rows without any sample would write back as a header-only file.
  expect_error(kHeader + "0.0,,,,,,,,,\n",
               "rec.csv: no samples (every triad of every row is empty)");
  expect_error("t_s,gx,gy,gz,ax,ay,az,mx,my,mZ\n" + ok,
               "rec.csv:1: header: column 10 is 'mZ', expected 'mz' (header "
               "t_s,gx,gy,gz,ax,ay,az,mx,my,mz)");
  expect_error("time,gx,gy,gz,ax,ay,az,mx,my,mz\n" + ok,
               "rec.csv:1: header: column 1 is 'time', expected 't_s' (header "
               "t_s,gx,gy,gz,ax,ay,az,mx,my,mz)");
  expect_error("t_s,gx,gy,gz,ax,ay,az\n" + ok,
               "rec.csv:1: header: column 'mx': missing (the line has 7 columns, expected 10)");
  // Binary junk is quoted safely and long fields are cut.
  expect_error(kHeader + std::string("0.01,\x01\xff", 7) + ",2,3,,,,,,\n",
               "rec.csv:2: column 'gx': '\\x01\\xff' is not a number");
  expect_error(kHeader + "0.01," + std::string(100, '7') + "x,2,3,,,,,,\n",
               "rec.csv:2: column 'gx': '" + std::string(40, '7') + "...' is not a number");
}

TEST(RecordingCsv, ReadErrorsNameThePath) {
  const std::filesystem::path missing =
      std::filesystem::path(::testing::TempDir()) / "imurig_no_such_dir" / "rec.csv";
  try {
    read_recording_csv(missing);
    ADD_FAILURE() << "no exception";
  } catch (const std::runtime_error& e) {
    EXPECT_EQ(std::string(e.what()).rfind(missing.string() + ": cannot open for reading", 0), 0u)
        << e.what();
  }
  ImuRecording one;
  one.gyr = {{0, Vec3(1, 2, 3)}};
  try {
    write_recording_csv(missing, one);
    ADD_FAILURE() << "no exception";
  } catch (const std::runtime_error& e) {
    EXPECT_EQ(std::string(e.what()).rfind(missing.string() + ": cannot open for writing", 0), 0u)
        << e.what();
  }

  // Errors from a file carry its path as the source name.
  const std::filesystem::path bad =
      std::filesystem::path(::testing::TempDir()) / "imurig_bad_recording.csv";
  {
    std::ofstream out(bad, std::ios::binary);
    out << kHeader << "0.01,1,2,3,4,5,x,,,\n";
  }
  try {
    read_recording_csv(bad);
    ADD_FAILURE() << "no exception";
  } catch (const std::runtime_error& e) {
    EXPECT_EQ(std::string(e.what()), bad.string() + ":2: column 'az': 'x' is not a number");
  }
  std::filesystem::remove(bad);
}

TEST(RecordingCsv, WriterRefusesWhatItCouldNotReadBack) {
  ImuRecording rec;
  rec.gyr = {{0, Vec3(1, 2, 3)}, {0, Vec3(1, 2, 3)}};
  EXPECT_THROW(format_recording_csv(rec), std::invalid_argument);
  rec.gyr = {{0, Vec3(1, std::nan(""), 3)}};
  EXPECT_THROW(format_recording_csv(rec), std::invalid_argument);
  EXPECT_THROW(format_recording_csv(ImuRecording{}), std::invalid_argument);
}

TEST(RecordingCsv, EstimatesInNedAndEnu) {
  std::vector<est::EstimateSample> estimates(2);
  estimates[0].t_ns = 10 * kMs;
  estimates[0].q_wb = from_euler_zyx(0.5, 0.1, kPi);
  estimates[0].gyro_bias = Vec3(0.001, -0.002, 1.0 / 3.0);
  estimates[1].t_ns = 20 * kMs;
  const std::string ned = format_estimates_csv(estimates, OutputFrame::kNed);
  const std::string expected_first =
      "0.01," + format_shortest(estimates[0].q_wb.w()) + "," +
      format_shortest(estimates[0].q_wb.x()) + "," + format_shortest(estimates[0].q_wb.y()) + "," +
      format_shortest(estimates[0].q_wb.z()) + ",0.001,-0.002,0.3333333333333333\n";
  EXPECT_EQ(ned, "t_s,qw,qx,qy,qz,bx,by,bz\n" + expected_first + "0.02,1,0,0,0,0,0,0\n");

  // ENU: q_enu_b = q_enu_ned ⊗ q_wb; body x of the identity attitude points north = ENU y.
  const std::string enu = format_estimates_csv(estimates, OutputFrame::kEnu);
  const double s = std::sqrt(0.5);
  EXPECT_NE(enu.find("\n0.02,0," + format_shortest(s) + "," + format_shortest(s) + ",0,0,0,0\n"),
            std::string::npos)
      << enu;
  const Quat q_enu_b = q_enu_ned() * Quat::Identity();
  EXPECT_LT((q_enu_b * Vec3::UnitX() - Vec3::UnitY()).norm(), 1e-15);
  EXPECT_LT((q_enu_b * Vec3::UnitZ() + Vec3::UnitZ()).norm(), 1e-15);  // down → −up

  const std::filesystem::path path =
      std::filesystem::path(::testing::TempDir()) / "imurig_estimates.csv";
  write_estimates_csv(path, estimates, OutputFrame::kNed);
  std::ifstream in(path, std::ios::binary);
  const std::string content((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
  EXPECT_EQ(content, ned);
  std::filesystem::remove(path);
}

TEST(FloatFormat, ShortestRoundTrip) {
  EXPECT_EQ(format_shortest(0.1), "0.1");
  EXPECT_EQ(format_shortest(1.0 / 3.0), "0.3333333333333333");
  EXPECT_EQ(format_shortest(1e21), "1e+21");
  EXPECT_EQ(format_shortest(-0.0), "-0");
  EXPECT_EQ(format_shortest(100.0), "100");
  EXPECT_EQ(format_shortest(std::numeric_limits<double>::infinity()), "inf");
  sim::NormalGenerator rng(9);
  std::string text;
  for (int i = 0; i < 10'000; ++i) {
    const double v = rng.normal(0, 1) * std::pow(10.0, rng.normal(0, 50));
    text.clear();
    append_shortest(text, v);
    double back = 0.0;
    const auto result = std::from_chars(text.data(), text.data() + text.size(), back);
    EXPECT_EQ(result.ptr, text.data() + text.size()) << text;
    EXPECT_EQ(back, v) << text;
    EXPECT_LE(text.size(), static_cast<std::size_t>(kShortestMaxChars));
  }
  EXPECT_EQ(format_shortest(std::numeric_limits<double>::lowest()).size(), 24u);
}

}  // namespace
}  // namespace imurig::io
