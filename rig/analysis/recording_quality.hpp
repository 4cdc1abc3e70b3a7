// Warnings about a recording's implausible samples and sample timing, as `rig estimate`,
// `rig analyze` and `rig import` print them (docs/robustness.md).
#pragma once

#include <string>
#include <vector>

#include "estimators/plausibility.hpp"

namespace imurig::analysis {

/// One line per finding (without a "warning:" prefix): implausible samples per sensor, a rate
/// above the accepted range, gaps beyond est::kMaxGapS. Empty for a clean recording.
std::vector<std::string> recording_quality_warnings(const est::PlausibilityReport& plausibility,
                                                    const est::TimingReport& timing);

/// The error text for a gyro rate below est::kMinSampleRateHz.
std::string low_rate_message(const est::TimingReport& timing);

}  // namespace imurig::analysis
