// A run's phases as motion segments in SI: what the turntable (or the simulated one) executes.
// The kinds map 1:1 onto rig/sim's ProfilePhase kinds (kRest, kRevolutions, kDuration) with the
// same semantics: every rotating segment starts and ends at rest, a kDuration segment's duration
// includes its ramps, a kRevolutions segment turns exactly N·2π (a relative move, so it ends at an
// exact angle: docs/campaign.md, "Truth on the rig"). Degrees become radians here, once.
#pragma once

#include <cstddef>
#include <vector>

#include "sequences/sequence.hpp"

namespace imurig::seq {

struct MotionSegment {
  enum class Kind {
    kRest,         // hold still for duration_s (rest, static, rest_until_end)
    kRevolutions,  // turn exactly revolutions·2π, direction = sign of rate_rad_s
    kDuration,     // rotate for duration_s in total, ramps included
  };
  Kind kind = Kind::kRest;
  double rate_rad_s = 0.0;   // signed cruise rate of a rotating segment
  double revolutions = 0.0;  // kRevolutions, > 0
  double duration_s = 0.0;   // kRest, kDuration

  friend bool operator==(const MotionSegment&, const MotionSegment&) = default;
};

/// One segment per phase, in order (so segment i is phase i). rest_until_end becomes a rest
/// until record_length_s, with the rotations' ramps at `table_accel_dps2`; 0 s if the phases
/// before it already fill the record. Throws std::invalid_argument like build_timeline().
std::vector<MotionSegment> to_motion_segments(const Run& run, double table_accel_dps2);

/// Everything a turntable profile needs for one run of the campaign.
struct MotionPlan {
  std::vector<MotionSegment> segments;
  double accel_rad_s2 = 0.0;  // the campaign's table acceleration
  double record_s = 0.0;      // the run's record length
};
MotionPlan to_motion_plan(const Campaign& campaign, std::size_t run_index);

}  // namespace imurig::seq
