#include "rig/analysis/orientation_scores.hpp"

#include <algorithm>
#include <cmath>
#include <cstdlib>
#include <fstream>
#include <sstream>
#include <stdexcept>

namespace imurig::analysis {
namespace {

std::vector<std::string> split_csv_fields(const std::string& line) {
  std::vector<std::string> out;
  std::string field;
  std::istringstream in(line);
  while (std::getline(in, field, ',')) {
    const auto b = field.find_first_not_of(" \t\r");
    const auto e = field.find_last_not_of(" \t\r");
    out.push_back(b == std::string::npos ? "" : field.substr(b, e - b + 1));
  }
  return out;
}

double parse_csv_number(const std::string& text, const std::string& where,
                        const std::string& column) {
  char* end = nullptr;
  const double v = std::strtod(text.c_str(), &end);
  if (text.empty() || end != text.c_str() + text.size()) {
    throw std::runtime_error(where + ": column '" + column + "': '" + text + "' is not a number");
  }
  return v;
}

// Rotation about the world vertical by `angle`, rad.
Quat heading_rotation(double angle) {
  return Quat(std::cos(0.5 * angle), 0.0, 0.0, std::sin(0.5 * angle));
}

Quat error_quaternion(const Quat& q_est, const Quat& q_true) {
  Quat e = q_est * q_true.conjugate();
  if (e.w() < 0.0) e.coeffs() = -e.coeffs();
  return e.normalized();
}

}  // namespace

AttitudeSeries read_attitude_csv(const std::filesystem::path& path) {
  std::ifstream in(path);
  if (!in) throw std::runtime_error(path.string() + ": cannot open");
  std::string line;
  std::size_t line_no = 0;
  std::vector<std::string> header;
  while (header.empty() && std::getline(in, line)) {
    ++line_no;
    if (line.find_first_not_of(" \t\r") == std::string::npos || line[0] == '#') continue;
    header = split_csv_fields(line);
  }
  const std::string name = path.string();
  if (header.empty()) throw std::runtime_error(name + ": no header line");
  auto column = [&](const std::string& c, bool required) -> int {
    const auto it = std::find(header.begin(), header.end(), c);
    if (it == header.end()) {
      if (required) {
        throw std::runtime_error(name + ":" + std::to_string(line_no) + ": header has no column '" +
                                 c + "' (needs t_s,qw,qx,qy,qz[,moving])");
      }
      return -1;
    }
    return static_cast<int>(it - header.begin());
  };
  const int ct = column("t_s", true);
  const int cq[4] = {column("qw", true), column("qx", true), column("qy", true),
                     column("qz", true)};
  const int cm = column("moving", false);
  AttitudeSeries out;
  out.has_moving = cm >= 0;
  while (std::getline(in, line)) {
    ++line_no;
    if (line.find_first_not_of(" \t\r") == std::string::npos || line[0] == '#') continue;
    const std::vector<std::string> f = split_csv_fields(line);
    const std::string where = name + ":" + std::to_string(line_no);
    if (f.size() != header.size()) {
      throw std::runtime_error(where + ": " + std::to_string(f.size()) +
                               " fields, the header has " + std::to_string(header.size()));
    }
    TimedAttitude s;
    s.t_s = parse_csv_number(f[static_cast<std::size_t>(ct)], where, "t_s");
    if (!std::isfinite(s.t_s)) throw std::runtime_error(where + ": t_s is not finite");
    if (!out.samples.empty() && !(s.t_s > out.samples.back().t_s)) {
      throw std::runtime_error(where + ": t_s " + f[static_cast<std::size_t>(ct)] +
                               " is not after the previous row's");
    }
    double q[4];
    for (int k = 0; k < 4; ++k) {
      q[k] = parse_csv_number(f[static_cast<std::size_t>(cq[k])], where,
                              header[static_cast<std::size_t>(cq[k])]);
    }
    s.q = Quat(q[0], q[1], q[2], q[3]);
    if (cm >= 0)
      s.moving = parse_csv_number(f[static_cast<std::size_t>(cm)], where, "moving") != 0.0;
    out.samples.push_back(s);
  }
  if (out.samples.empty()) throw std::runtime_error(name + ": no data rows");
  return out;
}

ErrorAngles error_angles(const Quat& q_est, const Quat& q_true) {
  const Quat e = error_quaternion(q_est, q_true);
  const double w = std::min(1.0, e.w());
  ErrorAngles a;
  a.total = 2.0 * std::acos(w);
  a.heading = 2.0 * std::atan2(std::abs(e.z()), w);
  a.inclination = 2.0 * std::acos(std::min(1.0, std::sqrt(w * w + e.z() * e.z())));
  return a;
}

OrientationScores score_orientation(std::span<const TimedAttitude> estimate,
                                    std::span<const TimedAttitude> truth,
                                    const ScoreOptions& options) {
  // Pairs (estimate index, truth index) by nearest timestamp; both series are sorted.
  std::vector<std::pair<std::size_t, std::size_t>> pairs;
  OrientationScores s;
  std::size_t j = 0;
  for (std::size_t i = 0; i < truth.size(); ++i) {
    const TimedAttitude& t = truth[i];
    if ((options.moving_only && !t.moving) || !t.q.coeffs().allFinite() ||
        t.q.coeffs().norm() == 0.0) {
      continue;
    }
    while (j + 1 < estimate.size() &&
           std::abs(estimate[j + 1].t_s - t.t_s) <= std::abs(estimate[j].t_s - t.t_s)) {
      ++j;
    }
    if (estimate.empty() || std::abs(estimate[j].t_s - t.t_s) > options.tolerance_s ||
        !estimate[j].q.coeffs().allFinite()) {
      ++s.unmatched;
      continue;
    }
    pairs.emplace_back(j, i);
  }
  if (pairs.empty()) {
    throw std::runtime_error(
        "no truth sample to score: none " + std::string(options.moving_only ? "moving, " : "") +
        "finite and with an estimate within " + std::to_string(options.tolerance_s) + " s");
  }
  Quat offset = Quat::Identity();
  if (options.remove_heading_offset) {
    // Circular mean of the signed heading error 2·atan2(e_z, e_w).
    double c = 0.0;
    double sn = 0.0;
    for (const auto& [ie, it] : pairs) {
      const Quat e = error_quaternion(estimate[ie].q.normalized(), truth[it].q.normalized());
      const double h = 2.0 * std::atan2(e.z(), e.w());
      c += std::cos(h);
      sn += std::sin(h);
    }
    const double mean = std::atan2(sn, c);
    s.heading_offset_deg = mean * kRadToDeg;
    offset = heading_rotation(-mean);
  }
  double st = 0.0;
  double sh = 0.0;
  double si = 0.0;
  for (const auto& [ie, it] : pairs) {
    const ErrorAngles a =
        error_angles(offset * estimate[ie].q.normalized(), truth[it].q.normalized());
    st += a.total * a.total;
    sh += a.heading * a.heading;
    si += a.inclination * a.inclination;
  }
  const double n = static_cast<double>(pairs.size());
  s.scored = pairs.size();
  s.total_deg = std::sqrt(st / n) * kRadToDeg;
  s.heading_deg = std::sqrt(sh / n) * kRadToDeg;
  s.inclination_deg = std::sqrt(si / n) * kRadToDeg;
  return s;
}

}  // namespace imurig::analysis
