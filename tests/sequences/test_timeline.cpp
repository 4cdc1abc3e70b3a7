// Timeline numbers against hand computation, and against rig/sim's ScriptedProfile (the
// simulated turntable executes the same segments, so planned and simulated times must agree).
#include <gtest/gtest.h>

#include <cmath>

#include "rig/sim/table_profile.hpp"
#include "sequences/motion_segments.hpp"
#include "sequences/sequence_parser.hpp"
#include "sequences/timeline.hpp"
#include "tests/sequences/sequence_test_support.hpp"

namespace imurig::seq {
namespace {

using test::shipped;

// 10 s rest; 2 turns at 90 °/s; 20 s at −90 °/s; rest until 60 s. Table at 180 °/s².
Campaign simple_campaign() {
  return parse_campaign_string(R"(name = "simple"
[[runs]]
name = "a"
record_length_s = 60
phases = [
  { kind = "rest", duration_s = 10 },
  { kind = "rotate", rate_dps = 90, revolutions = 2 },
  { kind = "rotate", rate_dps = -90, duration_s = 20 },
  { kind = "rest_until_end" },
]
)",
                               "simple.toml");
}

TEST(Timeline, SimpleRunByHand) {
  const Timeline tl = build_timeline(simple_campaign());
  ASSERT_EQ(tl.runs.size(), 1u);
  const RunTiming& r = tl.runs[0];
  ASSERT_EQ(r.phases.size(), 4u);
  // Rest: 0 → 10 s.
  EXPECT_DOUBLE_EQ(r.phases[0].start_s, 0.0);
  EXPECT_DOUBLE_EQ(r.phases[0].end_s, 10.0);
  // 2 turns at 90 °/s, ramps 90/180 = 0.5 s each turning 22.5° each; the cruise covers
  // 720 − 45 = 675° in 7.5 s: 8.5 s in total, 10 → 18.5 s.
  EXPECT_NEAR(r.phases[1].ramp_s, 0.5, 1e-12);
  EXPECT_NEAR(r.phases[1].cruise_s, 7.5, 1e-12);
  EXPECT_NEAR(r.phases[1].end_s, 18.5, 1e-12);
  EXPECT_NEAR(r.phases[1].peak_rate_dps, 90.0, 1e-12);
  EXPECT_DOUBLE_EQ(r.phases[1].angle_deg, 720.0);
  // 20 s at −90 °/s, ramps included: cruise 19 s; angle −90·(0.5 + 19) = −1755°.
  EXPECT_NEAR(r.phases[2].end_s, 38.5, 1e-12);
  EXPECT_NEAR(r.phases[2].cruise_s, 19.0, 1e-12);
  EXPECT_NEAR(r.phases[2].angle_deg, -1755.0, 1e-9);
  EXPECT_NEAR(r.phases[2].peak_rate_dps, -90.0, 1e-12);
  // Rest until the record ends.
  EXPECT_NEAR(r.phases[3].start_s, 38.5, 1e-12);
  EXPECT_DOUBLE_EQ(r.phases[3].end_s, 60.0);
  EXPECT_TRUE(r.has_motion);
  EXPECT_DOUBLE_EQ(r.motion_start_s, 10.0);
  EXPECT_NEAR(r.motion_end_s, 38.5, 1e-12);
  EXPECT_DOUBLE_EQ(r.record_s, 60.0);
  EXPECT_DOUBLE_EQ(tl.total_s, 60.0);
  // 60 s: 6000 gyro and accelerometer samples, 1500 magnetometer, 60 temperature.
  EXPECT_EQ(r.samples.gyro, 6000u);
  EXPECT_EQ(r.samples.acc, 6000u);
  EXPECT_EQ(r.samples.mag, 1500u);
  EXPECT_EQ(r.samples.temperature, 60u);
  EXPECT_NEAR(r.bytes, 60.0 * 2107.0 * 512.0 / 496.0, 1e-6);
}

TEST(Timeline, TriangleWhenTooShort) {
  Campaign c = simple_campaign();
  c.runs[0].phases = {Phase::rotate_revolutions(360.0, 1.0), Phase::rotate_for(180.0, 1.0)};
  c.runs[0].record_length_s.reset();
  const RunTiming r = build_run_timing(c, 0);
  // One turn at 360 °/s under 180 °/s²: peak √(360·180) °/s, ramps of peak/180 s each.
  const double peak = std::sqrt(360.0 * 180.0);
  EXPECT_NEAR(r.phases[0].peak_rate_dps, peak, 1e-9);
  EXPECT_NEAR(r.phases[0].end_s, 2.0 * peak / 180.0, 1e-12);
  // 1 s at 180 °/s: peaks at 180·0.5 = 90 °/s, turns 45°.
  EXPECT_NEAR(r.phases[1].peak_rate_dps, 90.0, 1e-12);
  EXPECT_NEAR(r.phases[1].angle_deg, 45.0, 1e-9);
  EXPECT_NEAR(r.record_s, 2.0 * peak / 180.0 + 1.0, 1e-12);  // no record length: phases' end
}

TEST(Timeline, Table4Campaign) {
  const Timeline tl = build_timeline(parse_campaign_file(shipped("table4.toml")));
  ASSERT_EQ(tl.runs.size(), 5u);
  EXPECT_DOUBLE_EQ(tl.total_s, 3000.0);  // five 10-minute records back to back
  const double rates[] = {18, 36, 90, 180, 270};
  const double revs[] = {13, 25, 65, 120, 180};
  for (std::size_t i = 0; i < 5; ++i) {
    const RunTiming& r = tl.runs[i];
    EXPECT_DOUBLE_EQ(r.start_s, 600.0 * static_cast<double>(i));
    EXPECT_DOUBLE_EQ(r.motion_start_s, 100.0);
    // N·360/ω of cruise-equivalent plus one ramp ω/α.
    const double motion = revs[i] * 360.0 / rates[i] + rates[i] / 180.0;
    EXPECT_NEAR(r.motion_end_s, 100.0 + motion, 1e-9) << r.name;
    EXPECT_DOUBLE_EQ(r.phases[2].end_s, 600.0);
  }
  EXPECT_NEAR(tl.runs[0].motion_end_s, 360.1, 1e-9);
  EXPECT_NEAR(tl.runs[4].motion_end_s, 341.5, 1e-9);
  EXPECT_EQ(tl.samples.gyro, 300000u);
  EXPECT_EQ(format_duration(tl.total_s), "50 min 00 s");
}

TEST(Timeline, AllanStatic) {
  const Timeline tl = build_timeline(parse_campaign_file(shipped("allan-static.toml")));
  EXPECT_DOUBLE_EQ(tl.total_s, 25200.0);
  EXPECT_EQ(tl.runs[0].samples.gyro, 2520000u);
  EXPECT_FALSE(tl.runs[0].has_motion);
  EXPECT_EQ(format_duration(tl.total_s), "7 h 00 min 00 s");
  EXPECT_EQ(format_duration(40.0), "40.0 s");
}

TEST(Timeline, UndefinedValuesThrow) {
  Campaign c = simple_campaign();
  c.runs[0].phases[0].duration_s = -1.0;
  EXPECT_THROW(build_timeline(c), std::invalid_argument);
  c = simple_campaign();
  c.rig.table_accel_dps2 = 0.0;
  EXPECT_THROW(build_timeline(c), std::invalid_argument);
}

TEST(MotionSegments, MapOneToOneOntoProfilePhases) {
  const Campaign c = simple_campaign();
  const MotionPlan plan = to_motion_plan(c, 0);
  ASSERT_EQ(plan.segments.size(), 4u);
  EXPECT_EQ(plan.segments[0], (MotionSegment{MotionSegment::Kind::kRest, 0.0, 0.0, 10.0}));
  EXPECT_EQ(plan.segments[1].kind, MotionSegment::Kind::kRevolutions);
  EXPECT_DOUBLE_EQ(plan.segments[1].rate_rad_s, 90.0 * kDegToRad);
  EXPECT_DOUBLE_EQ(plan.segments[1].revolutions, 2.0);
  EXPECT_EQ(plan.segments[2].kind, MotionSegment::Kind::kDuration);
  EXPECT_DOUBLE_EQ(plan.segments[2].rate_rad_s, -90.0 * kDegToRad);
  EXPECT_DOUBLE_EQ(plan.segments[2].duration_s, 20.0);
  EXPECT_EQ(plan.segments[3].kind, MotionSegment::Kind::kRest);  // rest_until_end resolved
  EXPECT_NEAR(plan.segments[3].duration_s, 21.5, 1e-12);
  EXPECT_DOUBLE_EQ(plan.accel_rad_s2, 180.0 * kDegToRad);
  EXPECT_DOUBLE_EQ(plan.record_s, 60.0);
}

// The lead's mapping onto the simulator: kinds 1:1, SI values as they are.
sim::ScriptedProfile to_profile(const MotionPlan& plan) {
  std::vector<sim::ProfilePhase> phases;
  for (const MotionSegment& s : plan.segments) {
    switch (s.kind) {
      case MotionSegment::Kind::kRest:
        phases.push_back(sim::ProfilePhase::rest(s.duration_s));
        break;
      case MotionSegment::Kind::kRevolutions:
        phases.push_back(sim::ProfilePhase::revolutions_at(s.rate_rad_s, s.revolutions));
        break;
      case MotionSegment::Kind::kDuration:
        phases.push_back(sim::ProfilePhase::rotate_for(s.rate_rad_s, s.duration_s));
        break;
    }
  }
  return sim::ScriptedProfile(std::move(phases), plan.accel_rad_s2);
}

TEST(MotionSegments, TimelineAgreesWithTheSimulatedTurntable) {
  std::vector<Campaign> campaigns;
  for (const char* name : {"table4.toml", "simulation6.toml", "allan-static.toml", "smoke.toml"}) {
    campaigns.push_back(parse_campaign_file(shipped(name)));
  }
  campaigns.push_back(simple_campaign());
  for (const Campaign& c : campaigns) {
    const Timeline tl = build_timeline(c);
    for (std::size_t r = 0; r < c.runs.size(); ++r) {
      SCOPED_TRACE(c.runs[r].name);
      const sim::ScriptedProfile profile = to_profile(to_motion_plan(c, r));
      const RunTiming& rt = tl.runs[r];
      ASSERT_EQ(profile.phases().size(), rt.phases.size());
      for (std::size_t i = 0; i < rt.phases.size(); ++i) {
        EXPECT_NEAR(profile.phase_start_s(i), rt.phases[i].start_s, 1e-9);
        EXPECT_NEAR(profile.phase_end_s(i), rt.phases[i].end_s, 1e-9);
        EXPECT_NEAR(profile.phase_end_angle_rad(i) - (i ? profile.phase_end_angle_rad(i - 1) : 0.0),
                    rt.phases[i].angle_deg * kDegToRad, 1e-9);
      }
      EXPECT_NEAR(profile.duration_s(), rt.record_s, 1e-9);
      if (rt.has_motion) {
        EXPECT_NEAR(profile.motion_start_s(), rt.motion_start_s, 1e-9);
        EXPECT_NEAR(profile.motion_end_s(), rt.motion_end_s, 1e-9);
      }
    }
  }
  // And the paper's scenario profile for run 1 is the same motion.
  const sim::ScriptedProfile paper = sim::paper_scenario_profile(18.0, 13.0);
  const RunTiming run1 = build_timeline(campaigns[0]).runs[0];
  EXPECT_NEAR(paper.motion_end_s(), run1.motion_end_s, 1e-9);
}

}  // namespace
}  // namespace imurig::seq
