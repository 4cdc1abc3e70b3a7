#include "estimators/plausibility.hpp"

#include <algorithm>
#include <vector>

namespace imurig::est {

namespace plausibility_detail {

template <typename Plausible>
ImplausibleCount count_implausible(const std::vector<TriadSample>& samples, Plausible plausible) {
  ImplausibleCount out;
  for (const TriadSample& s : samples) {
    if (plausible(s.v)) continue;
    if (out.count == 0) out.first_t_ns = s.t_ns;
    ++out.count;
  }
  return out;
}

template <typename Plausible>
ImplausibleCount remove_implausible(std::vector<TriadSample>& samples, Plausible plausible) {
  const ImplausibleCount out = count_implausible(samples, plausible);
  if (out.count > 0) {
    std::erase_if(samples, [&](const TriadSample& s) { return !plausible(s.v); });
  }
  return out;
}

}  // namespace plausibility_detail

PlausibilityReport screen_recording(ImuRecording& recording) {
  PlausibilityReport report;
  report.gyr = plausibility_detail::count_implausible(recording.gyr, plausible_gyr);
  report.acc = plausibility_detail::remove_implausible(recording.acc, plausible_acc);
  report.mag = plausibility_detail::remove_implausible(recording.mag, plausible_mag);
  return report;
}

TimingReport check_sample_timing(const ImuRecording& recording) {
  TimingReport report;
  const std::vector<TriadSample>& gyr = recording.gyr;
  if (gyr.size() < 2) return report;
  std::vector<double> steps;
  steps.reserve(gyr.size() - 1);
  for (std::size_t k = 1; k < gyr.size(); ++k) {
    // Unsigned difference: exact even where the signed one of two extreme times would overflow.
    const double step_s = static_cast<double>(static_cast<std::uint64_t>(gyr[k].t_ns) -
                                              static_cast<std::uint64_t>(gyr[k - 1].t_ns)) *
                          1e-9;
    steps.push_back(step_s);
    if (step_s > kMaxGapS) ++report.gaps;
    if (step_s > report.largest_gap_s) {
      report.largest_gap_s = step_s;
      report.largest_gap_t_ns = gyr[k].t_ns;
    }
  }
  const auto middle = steps.begin() + static_cast<std::ptrdiff_t>(steps.size() / 2);
  std::nth_element(steps.begin(), middle, steps.end());
  if (*middle > 0.0) report.gyr_rate_hz = 1.0 / *middle;
  return report;
}

}  // namespace imurig::est
