#include "sequences/motion_segments.hpp"

#include "sequences/timeline.hpp"

namespace imurig::seq {

std::vector<MotionSegment> to_motion_segments(const Run& run, double table_accel_dps2) {
  // The timeline resolves rest_until_end and checks that every value is usable.
  Campaign one;
  one.rig.table_accel_dps2 = table_accel_dps2;
  one.runs.push_back(run);
  const RunTiming timing = build_run_timing(one, 0);

  std::vector<MotionSegment> out;
  out.reserve(run.phases.size());
  for (std::size_t i = 0; i < run.phases.size(); ++i) {
    const Phase& p = run.phases[i];
    MotionSegment s;
    switch (p.kind) {
      case Phase::Kind::kRest:
      case Phase::Kind::kStatic:
        s.kind = MotionSegment::Kind::kRest;
        s.duration_s = p.duration_s;
        break;
      case Phase::Kind::kRestUntilEnd:
        s.kind = MotionSegment::Kind::kRest;
        s.duration_s = timing.phases[i].duration_s();
        break;
      case Phase::Kind::kRotateRevolutions:
        s.kind = MotionSegment::Kind::kRevolutions;
        s.rate_rad_s = p.rate_dps * kDegToRad;
        s.revolutions = p.revolutions;
        break;
      case Phase::Kind::kRotateFor:
        s.kind = MotionSegment::Kind::kDuration;
        s.rate_rad_s = p.rate_dps * kDegToRad;
        s.duration_s = p.duration_s;
        break;
    }
    out.push_back(s);
  }
  return out;
}

MotionPlan to_motion_plan(const Campaign& campaign, std::size_t run_index) {
  const Run& run = campaign.runs.at(run_index);
  MotionPlan plan;
  plan.segments = to_motion_segments(run, campaign.rig.table_accel_dps2);
  plan.accel_rad_s2 = campaign.rig.table_accel_dps2 * kDegToRad;
  plan.record_s = build_run_timing(campaign, run_index).record_s;
  return plan;
}

}  // namespace imurig::seq
