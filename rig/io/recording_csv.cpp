#include "rig/io/recording_csv.hpp"
#include "rig/io/text_file.hpp"

#include <algorithm>
#include <cerrno>
#include <charconv>
#include <cmath>
#include <cstring>
#include <fstream>
#include <iterator>
#include <limits>
#include <stdexcept>
#include <system_error>

#include "estimators/quaternion.hpp"
#include "rig/io/float_format.hpp"

namespace imurig::io {

namespace {

constexpr std::string_view kBom = "\xEF\xBB\xBF";
constexpr std::size_t kColumns = kRecordingColumns.size();
constexpr std::array<std::string_view, 3> kSensorNames = {"gyro", "accelerometer", "magnetometer"};
constexpr std::uint64_t kNsPerS = 1'000'000'000;

bool is_blank(char c) {
  return c == ' ' || c == '\t' || c == '\r';
}
bool is_digit(char c) {
  return c >= '0' && c <= '9';
}

std::string_view trim(std::string_view s) {
  while (!s.empty() && is_blank(s.front())) s.remove_prefix(1);
  while (!s.empty() && is_blank(s.back())) s.remove_suffix(1);
  return s;
}

bool all_digits(std::string_view s) {
  return std::all_of(s.begin(), s.end(), is_digit);
}

// Field text for an error message: quoted, at most 40 bytes, non-printable bytes as \xNN, so a
// binary or huge field cannot garble the message.
std::string quote(std::string_view s) {
  constexpr std::size_t kMaxShown = 40;
  constexpr char kHex[] = "0123456789abcdef";
  std::string out = "'";
  for (std::size_t i = 0; i < s.size() && i < kMaxShown; ++i) {
    const auto c = static_cast<unsigned char>(s[i]);
    if (c >= 0x20 && c < 0x7f) {
      out += static_cast<char>(c);
    } else {
      out += "\\x";
      out += kHex[c >> 4];
      out += kHex[c & 0xf];
    }
  }
  if (s.size() > kMaxShown) out += "...";
  out += '\'';
  return out;
}

enum class NumberError { kNone, kNotNumber, kNotFinite, kOutOfRange };

std::string_view describe(NumberError error) {
  switch (error) {
    case NumberError::kNotNumber:
      return "is not a number";
    case NumberError::kNotFinite:
      return "is not finite";
    case NumberError::kOutOfRange:
      return "is out of range";
    case NumberError::kNone:
      break;
  }
  return "is valid";
}

// std::from_chars over the whole field (no locale, no allocation). A leading '+' is accepted as
// strtod would; from_chars itself does not take one.
NumberError parse_double(std::string_view s, double& out) {
  if (!s.empty() && s.front() == '+') {
    s.remove_prefix(1);
    if (!s.empty() && (s.front() == '+' || s.front() == '-')) return NumberError::kNotNumber;
  }
  if (s.empty()) return NumberError::kNotNumber;
  const char* end = s.data() + s.size();
  const std::from_chars_result result = std::from_chars(s.data(), end, out);
  if (result.ec == std::errc::invalid_argument || result.ptr != end) {
    return NumberError::kNotNumber;
  }
  if (result.ec == std::errc::result_out_of_range) return NumberError::kOutOfRange;
  if (!std::isfinite(out)) return NumberError::kNotFinite;  // "nan", "inf", "infinity"
  return NumberError::kNone;
}

// Seconds to integer nanoseconds. A plain decimal with at most 9 fractional digits is converted
// exactly (the writer's form, so write → read is bit-exact for any int64 time); anything else is
// read as a double and rounded to the nearest nanosecond.
NumberError parse_time_ns(std::string_view s, std::int64_t& out) {
  std::string_view body = s;
  bool negative = false;
  if (!body.empty() && (body.front() == '-' || body.front() == '+')) {
    negative = body.front() == '-';
    body.remove_prefix(1);
  }
  const std::size_t dot = body.find('.');
  std::string_view int_digits = body.substr(0, dot);
  const std::string_view frac_digits =
      dot == std::string_view::npos ? std::string_view() : body.substr(dot + 1);
  if (all_digits(int_digits) && all_digits(frac_digits) &&
      int_digits.size() + frac_digits.size() > 0 && frac_digits.size() <= 9) {
    while (!int_digits.empty() && int_digits.front() == '0') int_digits.remove_prefix(1);
    constexpr std::uint64_t kMax =
        static_cast<std::uint64_t>(std::numeric_limits<std::int64_t>::max());
    if (int_digits.size() > 10) return NumberError::kOutOfRange;
    std::uint64_t seconds = 0;
    for (const char c : int_digits) seconds = seconds * 10 + static_cast<std::uint64_t>(c - '0');
    if (seconds > kMax / kNsPerS) return NumberError::kOutOfRange;
    std::uint64_t fraction = 0;
    for (const char c : frac_digits) fraction = fraction * 10 + static_cast<std::uint64_t>(c - '0');
    for (std::size_t i = frac_digits.size(); i < 9; ++i) fraction *= 10;
    const std::uint64_t total = seconds * kNsPerS + fraction;
    if (total > kMax) return NumberError::kOutOfRange;
    out = negative ? -static_cast<std::int64_t>(total) : static_cast<std::int64_t>(total);
    return NumberError::kNone;
  }
  double t_s = 0.0;
  const NumberError error = parse_double(s, t_s);
  if (error != NumberError::kNone) return error;
  // |t| · 1e9 must fit int64 (±9.22e18 ns, ±292 years) after rounding.
  if (!(std::abs(t_s) < 9.2e9)) return NumberError::kOutOfRange;
  out = s_to_ns(t_s);
  return NumberError::kNone;
}

class Parser {
 public:
  explicit Parser(std::string_view source) : source_(source) {}

  [[noreturn]] void fail(std::string_view message) const {
    throw std::runtime_error(std::string(source_) + ":" + std::to_string(line_) + ": " +
                             std::string(message));
  }
  [[noreturn]] void fail(std::size_t column, std::string_view message) const {
    fail("column '" + std::string(kRecordingColumns[column]) + "': " + std::string(message));
  }

  ImuRecording parse(std::string_view text) {
    if (text.substr(0, kBom.size()) == kBom) text.remove_prefix(kBom.size());
    const std::size_t line_count =
        static_cast<std::size_t>(std::count(text.begin(), text.end(), '\n')) + 1;
    ImuRecording rec;
    rec.gyr.reserve(line_count);
    rec.acc.reserve(line_count);
    rec.mag.reserve(line_count);

    bool have_header = false;
    bool have_rows = false;
    std::size_t header_line = 0;
    std::size_t pos = 0;
    while (pos <= text.size()) {
      const std::size_t newline = text.find('\n', pos);
      const std::size_t stop = newline == std::string_view::npos ? text.size() : newline;
      const std::string_view line = text.substr(pos, stop - pos);
      ++line_;
      pos = stop + 1;
      const std::string_view content = trim(line);
      if (content.empty() || content.front() == '#') continue;
      if (!have_header) {
        check_header(line);
        have_header = true;
        header_line = line_;
      } else {
        parse_row(line, rec);
        have_rows = true;
      }
    }
    if (!have_header) {
      throw std::runtime_error(std::string(source_) +
                               ": empty file (no header line t_s,gx,gy,gz,ax,ay,az,mx,my,mz)");
    }
    if (!have_rows) {
      throw std::runtime_error(std::string(source_) + ": no data rows after the header (line " +
                               std::to_string(header_line) + ")");
    }
    if (rec.gyr.empty() && rec.acc.empty() && rec.mag.empty()) {
      // Rows whose triads are all empty carry no sample; a recording needs at least one (and
      // the writer refuses an empty recording, so every accepted file round-trips).
      throw std::runtime_error(std::string(source_) +
                               ": no samples (every triad of every row is empty)");
    }
    return rec;
  }

 private:
  // Splits a line at commas into exactly kColumns trimmed fields.
  std::array<std::string_view, kColumns> split(std::string_view line, bool header) const {
    const std::string prefix = header ? "header: " : "";
    std::array<std::string_view, kColumns> fields;
    std::size_t count = 0;
    std::size_t start = 0;
    for (;;) {
      const std::size_t comma = line.find(',', start);
      if (count == kColumns) {
        const auto columns = std::count(line.begin(), line.end(), ',') + 1;
        fail(prefix + "extra column after '" + std::string(kRecordingColumns.back()) +
             "' (the line has " + std::to_string(columns) + " columns, expected " +
             std::to_string(kColumns) + ")");
      }
      fields[count++] = trim(line.substr(
          start, comma == std::string_view::npos ? std::string_view::npos : comma - start));
      if (comma == std::string_view::npos) break;
      start = comma + 1;
    }
    if (count < kColumns) {
      fail(prefix + "column '" + std::string(kRecordingColumns[count]) +
           "': missing (the line has " + std::to_string(count) + " columns, expected " +
           std::to_string(kColumns) + ")");
    }
    return fields;
  }

  void check_header(std::string_view line) const {
    const std::array<std::string_view, kColumns> fields = split(line, true);
    for (std::size_t c = 0; c < kColumns; ++c) {
      if (fields[c] != kRecordingColumns[c]) {
        fail("header: column " + std::to_string(c + 1) + " is " + quote(fields[c]) +
             ", expected '" + std::string(kRecordingColumns[c]) +
             "' (header t_s,gx,gy,gz,ax,ay,az,mx,my,mz)");
      }
    }
  }

  void parse_row(std::string_view line, ImuRecording& rec) {
    const std::array<std::string_view, kColumns> fields = split(line, false);
    if (fields[0].empty()) fail(0, "empty (every row needs a time)");
    std::int64_t t_ns = 0;
    if (const NumberError e = parse_time_ns(fields[0], t_ns); e != NumberError::kNone) {
      fail(0, quote(fields[0]) + " " + std::string(describe(e)));
    }
    std::vector<TriadSample>* streams[3] = {&rec.gyr, &rec.acc, &rec.mag};
    for (std::size_t s = 0; s < 3; ++s) {
      const std::size_t first = 1 + 3 * s;
      const std::size_t empty = static_cast<std::size_t>(
          std::count_if(fields.begin() + static_cast<std::ptrdiff_t>(first),
                        fields.begin() + static_cast<std::ptrdiff_t>(first + 3),
                        [](std::string_view f) { return f.empty(); }));
      if (empty == 3) continue;
      if (empty != 0) {
        std::size_t set = first;
        while (fields[set].empty()) ++set;
        std::size_t missing = first;
        while (!fields[missing].empty()) ++missing;
        fail(missing, "empty while '" + std::string(kRecordingColumns[set]) +
                          "' is set (a triad is all three fields or none)");
      }
      Vec3 v;
      for (std::size_t k = 0; k < 3; ++k) {
        const std::size_t c = first + k;
        if (const NumberError e = parse_double(fields[c], v[static_cast<Eigen::Index>(k)]);
            e != NumberError::kNone) {
          fail(c, quote(fields[c]) + " " + std::string(describe(e)));
        }
      }
      if (have_last_[s] && t_ns <= last_t_ns_[s]) {
        fail(0, quote(fields[0]) + " is not after the previous " + std::string(kSensorNames[s]) +
                    " sample's time (line " + std::to_string(last_line_[s]) + ")");
      }
      have_last_[s] = true;
      last_t_ns_[s] = t_ns;
      last_line_[s] = line_;
      streams[s]->push_back({t_ns, v});
    }
  }

  std::string_view source_;
  std::size_t line_ = 0;
  bool have_last_[3] = {false, false, false};
  std::int64_t last_t_ns_[3] = {0, 0, 0};
  std::size_t last_line_[3] = {0, 0, 0};
};

void check_stream(const std::vector<TriadSample>& samples, std::string_view sensor) {
  for (std::size_t i = 0; i < samples.size(); ++i) {
    if (!samples[i].v.allFinite()) {
      throw std::invalid_argument("recording: " + std::string(sensor) + " sample " +
                                  std::to_string(i) + " is not finite");
    }
    if (i > 0 && samples[i].t_ns <= samples[i - 1].t_ns) {
      throw std::invalid_argument("recording: " + std::string(sensor) + " sample " +
                                  std::to_string(i) + " at " + std::to_string(samples[i].t_ns) +
                                  " ns is not after the previous sample");
    }
  }
}

void append_triad(std::string& out, const Vec3& v) {
  for (int k = 0; k < 3; ++k) {
    out += ',';
    append_shortest(out, v[k]);
  }
}

}  // namespace

void append_time_s(std::string& out, std::int64_t t_ns) {
  // Magnitude through unsigned arithmetic so INT64_MIN is representable.
  const std::uint64_t magnitude =
      t_ns < 0 ? 0 - static_cast<std::uint64_t>(t_ns) : static_cast<std::uint64_t>(t_ns);
  if (t_ns < 0) out += '-';
  char buffer[24];
  const std::to_chars_result r =
      std::to_chars(buffer, buffer + sizeof(buffer), magnitude / kNsPerS);
  out.append(buffer, r.ptr);
  std::uint64_t fraction = magnitude % kNsPerS;
  if (fraction == 0) return;
  char digits[9];
  for (int i = 8; i >= 0; --i) {
    digits[i] = static_cast<char>('0' + fraction % 10);
    fraction /= 10;
  }
  int length = 9;
  while (digits[length - 1] == '0') --length;
  out += '.';
  out.append(digits, static_cast<std::size_t>(length));
}

ImuRecording parse_recording_csv(std::string_view text, std::string_view source_name) {
  return Parser(source_name).parse(text);
}

ImuRecording read_recording_csv(const std::filesystem::path& path) {
  const std::string text = read_text_file(path);
  return parse_recording_csv(text, path.string());
}

std::string format_recording_csv(const ImuRecording& rec) {
  if (rec.gyr.empty() && rec.acc.empty() && rec.mag.empty()) {
    throw std::invalid_argument("recording: no samples (a file without samples is not readable)");
  }
  check_stream(rec.gyr, "gyro");
  check_stream(rec.acc, "accelerometer");
  check_stream(rec.mag, "magnetometer");

  std::string out;
  out.reserve(64 + 80 * std::max({rec.gyr.size(), rec.acc.size(), rec.mag.size()}));
  for (std::size_t c = 0; c < kColumns; ++c) {
    if (c > 0) out += ',';
    out += kRecordingColumns[c];
  }
  out += '\n';

  const std::vector<TriadSample>* streams[3] = {&rec.gyr, &rec.acc, &rec.mag};
  std::size_t index[3] = {0, 0, 0};
  for (;;) {
    // One row per distinct timestamp: the earliest head of the three streams.
    bool any = false;
    std::int64_t t_ns = 0;
    for (std::size_t s = 0; s < 3; ++s) {
      if (index[s] >= streams[s]->size()) continue;
      const std::int64_t t = (*streams[s])[index[s]].t_ns;
      if (!any || t < t_ns) t_ns = t;
      any = true;
    }
    if (!any) break;
    append_time_s(out, t_ns);
    for (std::size_t s = 0; s < 3; ++s) {
      if (index[s] < streams[s]->size() && (*streams[s])[index[s]].t_ns == t_ns) {
        append_triad(out, (*streams[s])[index[s]++].v);
      } else {
        out += ",,,";
      }
    }
    out += '\n';
  }
  return out;
}

void write_recording_csv(const std::filesystem::path& path, const ImuRecording& recording) {
  write_text_file(path, format_recording_csv(recording));
}

std::string format_estimates_csv(const std::vector<est::EstimateSample>& estimates,
                                 OutputFrame frame) {
  std::string out;
  out.reserve(32 + 200 * estimates.size());
  for (std::size_t c = 0; c < kEstimateColumns.size(); ++c) {
    if (c > 0) out += ',';
    out += kEstimateColumns[c];
  }
  out += '\n';
  const Quat q_enu_ned_value = q_enu_ned();
  for (const est::EstimateSample& sample : estimates) {
    const Quat q = frame == OutputFrame::kEnu ? Quat(q_enu_ned_value * sample.q_wb) : sample.q_wb;
    append_time_s(out, sample.t_ns);
    for (const double value : {q.w(), q.x(), q.y(), q.z()}) {
      out += ',';
      append_shortest(out, value);
    }
    append_triad(out, sample.gyro_bias);
    out += '\n';
  }
  return out;
}

void write_estimates_csv(const std::filesystem::path& path,
                         const std::vector<est::EstimateSample>& estimates, OutputFrame frame) {
  write_text_file(path, format_estimates_csv(estimates, frame));
}

}  // namespace imurig::io
