#include "rig/exchange/attitude_truth.hpp"

#include <cmath>
#include <stdexcept>
#include <string>

#include "rig/analysis/orientation_scores.hpp"
#include "rig/analysis/pipeline.hpp"

namespace imurig::exchange {
namespace {

std::string_view first_data_line(std::string_view text) {
  if (text.starts_with("\xEF\xBB\xBF")) text.remove_prefix(3);
  while (!text.empty()) {
    const std::size_t nl = text.find('\n');
    std::string_view line = text.substr(0, nl);
    text = nl == std::string_view::npos ? std::string_view() : text.substr(nl + 1);
    while (!line.empty() && (line.back() == '\r' || line.back() == ' ')) line.remove_suffix(1);
    if (!line.empty() && line.front() != '#') return line;
  }
  return {};
}

bool has_column(std::string_view header, std::string_view name) {
  std::size_t start = 0;
  while (start <= header.size()) {
    const std::size_t comma = header.find(',', start);
    std::string_view field = header.substr(
        start, comma == std::string_view::npos ? std::string_view::npos : comma - start);
    while (!field.empty() && field.front() == ' ') field.remove_prefix(1);
    while (!field.empty() && field.back() == ' ') field.remove_suffix(1);
    if (field == name) return true;
    if (comma == std::string_view::npos) break;
    start = comma + 1;
  }
  return false;
}

bool finite(const Quat& q) {
  return std::isfinite(q.w()) && std::isfinite(q.x()) && std::isfinite(q.y()) &&
         std::isfinite(q.z());
}

}  // namespace

bool is_attitude_truth_header(std::string_view text) {
  const std::string_view header = first_data_line(text);
  return has_column(header, "t_s") && has_column(header, "qw") && !has_column(header, "rate_rad_s");
}

TruthFile read_attitude_truth(const std::filesystem::path& path, std::span<const TriadSample> gyr) {
  const analysis::AttitudeSeries series = analysis::read_attitude_csv(path);
  TruthFile out;
  std::size_t occluded = 0;
  std::size_t moving = 0;
  std::size_t within_recording = 0;
  for (const analysis::TimedAttitude& s : series.samples) {
    if (!finite(s.q)) {
      ++occluded;
      continue;
    }
    est::TruthSample t;
    t.t_ns = static_cast<std::int64_t>(std::llround(s.t_s * 1e9));
    t.q_wb = s.q;  // as read: scored exactly as `rig estimate --truth` scores the file
    t.in_motion = s.moving;
    moving += s.moving ? 1 : 0;
    if (!gyr.empty() && t.t_ns >= gyr.front().t_ns && t.t_ns <= gyr.back().t_ns) {
      ++within_recording;
    }
    out.series.push_back(t);
  }
  const std::string name = path.string();
  if (out.series.empty()) {
    throw std::runtime_error(name + ": every row's quaternion is nan (no truth to score against)");
  }
  if (within_recording == 0) {
    throw std::runtime_error(name +
                             ": no truth row with a finite quaternion lies within the "
                             "recording's time span (t_s must be on the recording's clock)");
  }
  out.meta = {{"method", std::string(analysis::kAttitudeTruthMethod)},
              {"summary",
               {{"layout", "attitude"},
                {"rows", series.samples.size()},
                {"occluded_rows", occluded},
                {"has_moving", series.has_moving},
                {"moving_rows", moving}}}};
  return out;
}

}  // namespace imurig::exchange
