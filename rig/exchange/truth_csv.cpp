#include "rig/exchange/truth_csv.hpp"

#include <charconv>
#include <cmath>
#include <stdexcept>
#include <string>

#include "rig/io/float_format.hpp"
#include "rig/io/recording_csv.hpp"

namespace imurig::exchange {
namespace {

std::string_view trim(std::string_view s) {
  while (!s.empty() && (s.front() == ' ' || s.front() == '\t' || s.front() == '\r')) {
    s.remove_prefix(1);
  }
  while (!s.empty() && (s.back() == ' ' || s.back() == '\t' || s.back() == '\r')) {
    s.remove_suffix(1);
  }
  return s;
}

std::vector<std::string_view> split(std::string_view line) {
  std::vector<std::string_view> out;
  std::size_t start = 0;
  while (true) {
    const std::size_t comma = line.find(',', start);
    out.push_back(trim(
        line.substr(start, comma == std::string_view::npos ? line.size() - start : comma - start)));
    if (comma == std::string_view::npos) break;
    start = comma + 1;
  }
  return out;
}

std::optional<double> parse_double(std::string_view s) {
  if (s.empty()) return std::nullopt;
  if (s.front() == '+') s.remove_prefix(1);
  double v = 0.0;
  const auto [ptr, ec] = std::from_chars(s.data(), s.data() + s.size(), v);
  if (ec != std::errc() || ptr != s.data() + s.size() || !std::isfinite(v)) return std::nullopt;
  return v;
}

}  // namespace

std::optional<std::int64_t> parse_time_s(std::string_view s) {
  if (s.empty()) return std::nullopt;
  std::string_view body = s;
  bool negative = false;
  if (body.front() == '-' || body.front() == '+') {
    negative = body.front() == '-';
    body.remove_prefix(1);
  }
  const std::size_t dot = body.find('.');
  const std::string_view whole = body.substr(0, dot);
  const std::string_view frac = dot == std::string_view::npos ? "" : body.substr(dot + 1);
  const auto digits = [](std::string_view d) {
    return d.find_first_not_of("0123456789") == std::string_view::npos;
  };
  if (!whole.empty() && whole.size() <= 9 && frac.size() <= 9 && digits(whole) && digits(frac) &&
      !(dot != std::string_view::npos && frac.empty())) {
    std::int64_t sec = 0;
    for (char c : whole) sec = sec * 10 + (c - '0');
    std::int64_t ns = 0;
    for (std::size_t i = 0; i < 9; ++i) ns = ns * 10 + (i < frac.size() ? frac[i] - '0' : 0);
    const std::int64_t t = sec * 1'000'000'000 + ns;
    return negative ? -t : t;
  }
  const std::optional<double> v = parse_double(s);
  if (!v || std::abs(*v) > 9.2e9) return std::nullopt;
  return static_cast<std::int64_t>(std::llround(*v * 1e9));
}

std::string format_truth_csv(std::span<const est::TruthSample> series, const nlohmann::json& meta) {
  std::string out;
  out.reserve(series.size() * 120 + 256);
  if (!meta.empty()) {
    out += kTruthMetaPrefix;
    out += meta.dump();
    out += '\n';
  }
  for (std::size_t i = 0; i < kTruthColumns.size(); ++i) {
    if (i > 0) out += ',';
    out += kTruthColumns[i];
  }
  out += '\n';
  for (const est::TruthSample& t : series) {
    io::append_time_s(out, t.t_ns);
    for (double v : {t.q_wb.w(), t.q_wb.x(), t.q_wb.y(), t.q_wb.z(), t.table_rate_rad_s}) {
      out += ',';
      io::append_shortest(out, v);
    }
    out += t.in_motion ? ",1" : ",0";
    if (t.gyro_bias_rad_s) {
      for (int k = 0; k < 3; ++k) {
        out += ',';
        io::append_shortest(out, (*t.gyro_bias_rad_s)[k]);
      }
    } else {
      out += ",,,";
    }
    out += '\n';
  }
  return out;
}

TruthFile parse_truth_csv(std::string_view text, std::string_view source_name) {
  TruthFile out;
  const std::string src(source_name);
  if (text.starts_with("\xEF\xBB\xBF")) text.remove_prefix(3);
  bool header_seen = false;
  std::size_t line_no = 0;
  std::size_t pos = 0;
  while (pos <= text.size()) {
    const std::size_t nl = text.find('\n', pos);
    const std::string_view raw =
        text.substr(pos, nl == std::string_view::npos ? text.size() - pos : nl - pos);
    pos = nl == std::string_view::npos ? text.size() + 1 : nl + 1;
    ++line_no;
    const std::string where = src + ":" + std::to_string(line_no) + ": ";
    const std::string_view line = trim(raw);
    if (line.empty()) continue;
    if (line.front() == '#') {
      if (!header_seen && line.starts_with(trim(kTruthMetaPrefix))) {
        const std::string_view body = trim(line.substr(trim(kTruthMetaPrefix).size()));
        nlohmann::json meta = nlohmann::json::parse(body, nullptr, false);
        if (meta.is_discarded() || !meta.is_object()) {
          throw std::runtime_error(where + "the imurig-truth line is not a JSON object");
        }
        out.meta = std::move(meta);
      }
      continue;
    }
    const std::vector<std::string_view> fields = split(line);
    if (!header_seen) {
      bool ok = fields.size() == kTruthColumns.size();
      for (std::size_t i = 0; ok && i < fields.size(); ++i) ok = fields[i] == kTruthColumns[i];
      if (!ok) {
        std::string expected;
        for (std::string_view c : kTruthColumns)
          expected += (expected.empty() ? "" : ",") + std::string(c);
        throw std::runtime_error(where + "header '" + std::string(line) + "' is not '" + expected +
                                 "'");
      }
      header_seen = true;
      continue;
    }
    if (fields.size() != kTruthColumns.size()) {
      throw std::runtime_error(where + std::to_string(fields.size()) + " columns, expected " +
                               std::to_string(kTruthColumns.size()));
    }
    const auto number = [&](std::size_t i) {
      const std::optional<double> v = parse_double(fields[i]);
      if (!v) {
        throw std::runtime_error(where + "column '" + std::string(kTruthColumns[i]) + "': '" +
                                 std::string(fields[i]) + "' is not a number");
      }
      return *v;
    };
    est::TruthSample t;
    const std::optional<std::int64_t> t_ns = parse_time_s(fields[0]);
    if (!t_ns) {
      throw std::runtime_error(where + "column 't_s': '" + std::string(fields[0]) +
                               "' is not a number");
    }
    t.t_ns = *t_ns;
    if (!out.series.empty() && t.t_ns <= out.series.back().t_ns) {
      throw std::runtime_error(where + "t_s " + std::string(fields[0]) +
                               " is not after the previous row's");
    }
    t.q_wb = Quat(number(1), number(2), number(3), number(4));
    t.table_rate_rad_s = number(5);
    if (fields[6] != "0" && fields[6] != "1") {
      throw std::runtime_error(where + "column 'in_motion': '" + std::string(fields[6]) +
                               "' is not 0 or 1");
    }
    t.in_motion = fields[6] == "1";
    const int bias_set = static_cast<int>(!fields[7].empty()) +
                         static_cast<int>(!fields[8].empty()) +
                         static_cast<int>(!fields[9].empty());
    if (bias_set == 3) {
      t.gyro_bias_rad_s = Vec3(number(7), number(8), number(9));
    } else if (bias_set != 0) {
      throw std::runtime_error(where + "columns bx,by,bz: set all three or none");
    }
    out.series.push_back(t);
  }
  if (!header_seen) throw std::runtime_error(src + ": empty file (no header)");
  if (out.series.empty()) throw std::runtime_error(src + ": no truth rows");
  return out;
}

}  // namespace imurig::exchange
