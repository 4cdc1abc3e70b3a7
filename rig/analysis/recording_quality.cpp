#include "rig/analysis/recording_quality.hpp"

#include "estimators/recording.hpp"
#include "rig/io/float_format.hpp"

namespace imurig::analysis {

namespace recording_quality_detail {

void add_implausible(std::vector<std::string>& out, const est::ImplausibleCount& count,
                     const char* sensor, const char* bound, const char* action) {
  if (count.count == 0) return;
  out.push_back(std::to_string(count.count) + " implausible " + sensor +
                " samples (non-finite or beyond " + bound + " on an axis; the first at t = " +
                io::format_shortest(ns_to_s(count.first_t_ns)) + " s) " + action);
}

}  // namespace recording_quality_detail

std::vector<std::string> recording_quality_warnings(const est::PlausibilityReport& plausibility,
                                                    const est::TimingReport& timing) {
  namespace d = recording_quality_detail;
  std::vector<std::string> out;
  d::add_implausible(out, plausibility.gyr, "gyro", "100 rad/s",
                     "rejected: the previous rate is held over them");
  d::add_implausible(out, plausibility.acc, "accelerometer", "2000 m/s²", "rejected");
  d::add_implausible(out, plausibility.mag, "magnetometer", "5000 µT", "rejected");
  if (timing.rate_too_high()) {
    out.push_back("the gyro is sampled at " + io::format_shortest(timing.gyr_rate_hz) +
                  " Hz, above the accepted " + io::format_shortest(est::kMaxSampleRateHz) +
                  " Hz (are the times in seconds?)");
  }
  if (timing.gaps > 0) {
    out.push_back(std::to_string(timing.gaps) + " gaps longer than " +
                  io::format_shortest(est::kMaxGapS) + " s in the gyro (the longest " +
                  io::format_shortest(timing.largest_gap_s) +
                  " s, ending at t = " + io::format_shortest(ns_to_s(timing.largest_gap_t_ns)) +
                  " s): nothing is propagated across a gap and the filter is re-initialised "
                  "after each");
  }
  return out;
}

std::string low_rate_message(const est::TimingReport& timing) {
  return "the gyro is sampled at " + io::format_shortest(timing.gyr_rate_hz) +
         " Hz, below the accepted " + io::format_shortest(est::kMinSampleRateHz) +
         " Hz: a rate held for a whole step that long is no integration (docs/robustness.md)";
}

}  // namespace imurig::analysis
