// The Zaber driver against the simulated stage in-process, on virtual time, over a pipe paced at
// 115200 baud: the paper's Table 4 rotations end exactly on whole turns, read-backs follow the
// truth within their timing uncertainty, limits are enforced before motion, faults stop the run
// and stay latched until cleared, lost and garbled replies are retried or queried.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <vector>

#include "rig/devices/turntable/zaber_driver.hpp"
#include "tests/rig/turntable/turntable_test_support.hpp"

namespace imurig::rig {
namespace {

using namespace std::chrono_literals;
using test::StageBench;
using test::zaber_line;

constexpr double kM = zaber::kDefaultDegreesPerMicrostep;
constexpr std::int64_t kTurn = 1536000;

double secs(RigClock::duration d) {
  return std::chrono::duration<double>(d).count();
}

std::size_t count_prefix(const std::vector<std::string>& v, const std::string& prefix) {
  return static_cast<std::size_t>(std::count_if(v.begin(), v.end(), [&](const std::string& s) {
    return s.compare(0, prefix.size(), prefix) == 0;
  }));
}

// Checks every read-back against the world's truth: the stage sampled its counter somewhere in
// [t_host − u, t_host + u], so |read-back − truth(t_host)| <= ω·u + 1 microstep.
struct TruthCheck {
  StageBench& bench;
  double omega;  // microsteps/s, the fastest the table moves during the check
  std::size_t samples = 0;
  double worst_excess = -1e9;  // max of |error| − bound (must stay <= 0)
  double worst_commanded_excess = -1e9;

  void operator()(const PositionReading& r) {
    ++samples;
    const double t = seconds_since_start(r.t_host);
    const double u = secs(r.uncertainty);
    const double error =
        std::abs(static_cast<double>(r.microsteps) - bench.stage.world_microsteps(t));
    worst_excess = std::max(worst_excess, error - (omega * u + 1.0));
    // The driver's commanded profile is anchored with its own uncertainty.
    const CommandedMotion& c = bench.driver.commanded_motion();
    if (const auto expected = c.expected_degrees(r.t_host)) {
      const double e = std::abs(static_cast<double>(r.microsteps) - *expected / kM);
      worst_commanded_excess =
          std::max(worst_commanded_excess, e - (omega * (u + secs(c.start_uncertainty)) + 1.0));
    }
  }
};

WaitOptions with_check(TruthCheck& check) {
  WaitOptions w;
  w.on_sample = [&check](const PositionReading& r) { check(r); };
  return w;
}

// Older firmware answers `set comm.checksum 1` / `set comm.alert 1` with BADCOMMAND: the driver
// falls back (checksums on requests only, polling), says so once, and keeps working.
TEST(ZaberDriver, OlderFirmwareWithoutChecksumAndAlertSettingsStillWorks) {
  sim::ZaberStageConfig old_firmware;
  old_firmware.no_comm_checksum = true;
  old_firmware.no_comm_alert = true;
  StageBench b(old_firmware);
  const auto id = b.driver.identify();
  ASSERT_TRUE(id) << id.error().message;
  ASSERT_EQ(id->fallbacks.size(), 2u);
  EXPECT_NE(id->fallbacks[0].find("comm.checksum"), std::string::npos) << id->fallbacks[0];
  EXPECT_NE(id->fallbacks[0].find("requests keep their checksums"), std::string::npos);
  EXPECT_NE(id->fallbacks[1].find("comm.alert"), std::string::npos) << id->fallbacks[1];
  EXPECT_NE(id->fallbacks[1].find("polling"), std::string::npos);
  const auto again = b.driver.identify();
  ASSERT_TRUE(again) << again.error().message;
  EXPECT_TRUE(again->fallbacks.empty()) << "said once";
  ASSERT_TRUE(b.driver.home({})) << "homing works without alerts";
  ASSERT_TRUE(b.driver.move_revolutions(1.0, 90.0));
  const auto end = b.driver.wait_until_idle({});
  ASSERT_TRUE(end) << end.error().message;
  EXPECT_EQ(end->microsteps % kTurn, 0);
}

TEST(ZaberDriver, OnlyTheSettingTheFirmwareLacksFallsBack) {
  sim::ZaberStageConfig only_alerts_missing;
  only_alerts_missing.no_comm_alert = true;
  StageBench b(only_alerts_missing);
  const auto id = b.driver.identify();
  ASSERT_TRUE(id) << id.error().message;
  ASSERT_EQ(id->fallbacks.size(), 1u);
  EXPECT_NE(id->fallbacks[0].find("comm.alert"), std::string::npos);
}

TEST(ZaberDriver, IdentifiesAndReadsTheLimits) {
  StageBench b;
  const auto id = b.driver.identify();
  ASSERT_TRUE(id) << id.error().message;
  EXPECT_EQ(id->port, "sim:zaber");
  EXPECT_EQ(id->device_id, "60001");
  EXPECT_EQ(id->serial, "1000001");
  EXPECT_EQ(id->firmware, "7.38");
  EXPECT_EQ(id->degrees_per_microstep, kM);
  EXPECT_EQ(id->microsteps_per_revolution, kTurn);
  EXPECT_FALSE(id->homed);
  EXPECT_TRUE(id->warnings.has("WR"));
  const auto limits = b.driver.limits();
  ASSERT_TRUE(limits);
  EXPECT_NEAR(limits->max_rate_dps, 360.0, 1e-4);
  EXPECT_NEAR(limits->accel_dps2, 126 / 1.6384 * 1e4 * kM, 1e-9);
  // Checksums and alerts are switched on at the stage.
  EXPECT_EQ(count_prefix(b.stage.executed(), "set comm.checksum 1"), 1u);
  EXPECT_EQ(count_prefix(b.stage.executed(), "set comm.alert 1"), 1u);
  const auto st = b.driver.status();
  ASSERT_TRUE(st);
  EXPECT_EQ(st->warnings.summary(), "WR (no reference position (not homed))");
}

TEST(ZaberDriver, RescalesDegreesPerMicrostepToTheDevicesResolution) {
  sim::ZaberStageConfig stage;
  stage.resolution = 128;
  StageBench b(stage);
  const auto id = b.driver.identify();
  ASSERT_TRUE(id);
  EXPECT_EQ(id->degrees_per_microstep, kM / 2);
  EXPECT_EQ(id->microsteps_per_revolution, 2 * kTurn);
}

TEST(ZaberDriver, HomesAndClearsWr) {
  sim::ZaberStageConfig stage;
  stage.power_up_microsteps = 200000;  // 46.9° past the sensor
  StageBench b(stage);
  ASSERT_TRUE(b.driver.identify());
  const auto r = b.driver.home(WaitOptions{});
  ASSERT_TRUE(r) << r.error().message;
  EXPECT_TRUE(b.stage.homed());
  const auto p = b.driver.position();
  ASSERT_TRUE(p);
  EXPECT_EQ(p->microsteps, 0);
  EXPECT_EQ(b.stage.world_microsteps(b.now_s()), 0.0);
  const auto st = b.driver.status();
  ASSERT_TRUE(st);
  EXPECT_TRUE(st->warnings.empty());
}

// The paper's campaign (Table 4): rates and turns as sequences/table4.toml runs them.
struct Table4 {
  double rate_dps;
  double revolutions;
};
constexpr Table4 kTable4[] = {{18, 13}, {36, 25}, {90, 65}, {180, 120}, {270, 180}};

// Every Table 4 rotation in full (1250 s of rig time), read back at 1 Hz to keep the test fast;
// the 50 Hz read-back through the ramps is the next test.
TEST(ZaberDriver, Table4RotationsEndExactlyOnWholeTurns) {
  for (const Table4& c : kTable4) {
    SCOPED_TRACE(testing::Message() << c.rate_dps << " °/s × " << c.revolutions << " rev");
    StageBench b;
    ASSERT_TRUE(b.driver.identify());
    ASSERT_TRUE(b.driver.set_acceleration(180.0));
    const auto start = b.driver.position();
    ASSERT_TRUE(start);
    const std::int64_t expected =
        start->microsteps + static_cast<std::int64_t>(c.revolutions) * kTurn;
    TruthCheck check{b, c.rate_dps / kM * (1.0 + 1e-6)};
    const auto t0 = b.now_s();
    ASSERT_TRUE(b.driver.move_revolutions(c.revolutions, c.rate_dps));
    EXPECT_EQ(b.driver.target_microsteps(), expected);
    WaitOptions wait = with_check(check);
    wait.poll_period = 1s;
    const auto end = b.driver.wait_until_idle(wait);
    ASSERT_TRUE(end) << end.error().message;
    EXPECT_EQ(end->microsteps, expected);
    EXPECT_EQ(b.stage.counter(), expected);
    EXPECT_EQ(b.stage.world_microsteps(1e9), static_cast<double>(expected));
    EXPECT_LE(check.worst_excess, 0.0);
    EXPECT_LE(check.worst_commanded_excess, 0.0);
    // A read-back every second all the way.
    const double duration = b.now_s() - t0;
    EXPECT_NEAR(duration, c.revolutions * 360.0 / c.rate_dps + c.rate_dps / 180.24, 1.01);
    EXPECT_GE(static_cast<double>(check.samples), duration - 1.0);
    // The driver's model of the motion is the stage's: anchored where the stage started it, the
    // commanded trapezoid is the world's truth to a fraction of a microstep.
    CommandedMotion anchored = b.driver.commanded_motion();
    anchored.t_start = RigClock::time_point(std::chrono::nanoseconds(
        static_cast<std::int64_t>(std::llround(b.stage.trajectory().segments().front().t0 * 1e9))));
    double worst = 0.0;
    for (double t = b.stage.motion_start_s(); t < b.stage.motion_end_s(); t += 0.0137) {
      const auto e = anchored.expected_degrees(
          RigClock::time_point(std::chrono::nanoseconds(std::llround(t * 1e9))));
      worst = std::max(worst, std::abs(*e / kM - b.stage.world_microsteps(t)));
    }
    EXPECT_LT(worst, c.rate_dps / kM * 1e-9 + 1e-3);  // the ns rounding of the anchor
    // Alerts (the end of the move) arrived between replies and disturbed nothing.
    EXPECT_GE(b.driver.stats().alerts, 1u);
    EXPECT_EQ(b.driver.stats().stray_replies, 0u);
    EXPECT_EQ(b.driver.stats().timeouts, 0u);
    EXPECT_EQ(b.driver.stats().discarded_lines, 0u);
    // maxspeed was set to the phase's speed for the move and restored after it.
    EXPECT_EQ(b.stage.maxspeed(), 2516582);
  }
}

TEST(ZaberDriver, ReadBacksAt50HzFollowTheTruthThroughTheRamps) {
  StageBench b;
  ASSERT_TRUE(b.driver.identify());
  ASSERT_TRUE(b.driver.set_acceleration(180.0));
  const auto start = b.driver.position();
  ASSERT_TRUE(start);
  TruthCheck check{b, 270.0 / kM * (1.0 + 1e-6)};
  ASSERT_TRUE(b.driver.move_revolutions(3, -270.0));
  const auto end = b.driver.wait_until_idle(with_check(check));
  ASSERT_TRUE(end) << end.error().message;
  EXPECT_EQ(end->microsteps, start->microsteps - 3 * kTurn);
  EXPECT_LE(check.worst_excess, 0.0);
  EXPECT_LE(check.worst_commanded_excess, 0.0);
  // 3 turns at 270 °/s with 1.5 s of ramps: 5.5 s at 50 Hz.
  EXPECT_GE(check.samples, 270u);
  EXPECT_LE(check.samples, 280u);
}

TEST(ZaberDriver, RefusesRatesAboveMaxspeedBeforeAnythingMoves) {
  sim::ZaberStageConfig stage;
  stage.maxspeed = 1887437;  // 270 °/s
  StageBench b(stage);
  ASSERT_TRUE(b.driver.identify());
  const std::size_t sent = b.stage.executed().size();
  auto r = b.driver.move_velocity(300.0);
  EXPECT_EQ(r.code(), TurntableErrc::kLimitExceeded);
  EXPECT_NE(r.error().message.find("270.000 °/s"), std::string::npos) << r.error().message;
  EXPECT_NE(r.error().message.find("300.000 °/s"), std::string::npos) << r.error().message;
  r = b.driver.move_revolutions(2.0, -300.0);
  EXPECT_EQ(r.code(), TurntableErrc::kLimitExceeded);
  EXPECT_NE(r.error().message.find("270.000"), std::string::npos);
  EXPECT_EQ(b.driver.move_velocity(std::nan("")).code(), TurntableErrc::kInvalidArgument);
  EXPECT_EQ(b.driver.move_revolutions(0.0, 90.0).code(), TurntableErrc::kInvalidArgument);
  EXPECT_EQ(b.stage.executed().size(), sent);  // nothing was sent
  EXPECT_FALSE(b.stage.busy());
  // Exactly the limit is allowed.
  EXPECT_TRUE(b.driver.move_velocity(-270.0));
  EXPECT_TRUE(b.driver.stop());
}

TEST(ZaberDriver, EnforcesAccelerationLimitsBeforeMotion) {
  zaber::DriverConfig config;
  config.max_accel_dps2 = 1000.0;
  config.max_rate_dps = 200.0;
  StageBench b({}, config);
  ASSERT_TRUE(b.driver.identify());
  auto r = b.driver.set_acceleration(1500.0);
  EXPECT_EQ(r.code(), TurntableErrc::kLimitExceeded);
  EXPECT_NE(r.error().message.find("1000.000 °/s²"), std::string::npos) << r.error().message;
  EXPECT_EQ(count_prefix(b.stage.executed(), "set accel"), 0u);
  ASSERT_TRUE(b.driver.set_acceleration(900.0));
  EXPECT_EQ(b.stage.accel(), 629);  // 900 °/s² in wire units
  EXPECT_NEAR(b.driver.limits()->accel_dps2, 629 / 1.6384 * 1e4 * kM, 1e-9);
  // The rig's rate limit binds below the stage's.
  const auto v = b.driver.move_velocity(250.0);
  EXPECT_EQ(v.code(), TurntableErrc::kLimitExceeded);
  EXPECT_NE(v.error().message.find("rig's limit 200.000"), std::string::npos);
  EXPECT_EQ(b.driver.limits()->max_rate_dps, 200.0);
  // The stage's own range (no rig limit): its BADDATA is the acceleration limit.
  StageBench c;
  ASSERT_TRUE(c.driver.identify());
  r = c.driver.set_acceleration(8000.0);
  EXPECT_EQ(r.code(), TurntableErrc::kLimitExceeded);
  EXPECT_NE(r.error().message.find("BADDATA"), std::string::npos) << r.error().message;
}

TEST(ZaberDriver, DurationPhaseRunsAsMoveVelThenStop) {
  StageBench b;
  ASSERT_TRUE(b.driver.identify());
  ASSERT_TRUE(b.driver.set_acceleration(180.0));
  TruthCheck check{b, 90.0 / kM * (1.0 + 1e-6)};
  ASSERT_TRUE(b.driver.move_velocity(-90.0));
  EXPECT_EQ(b.driver.commanded_motion().kind, CommandedMotion::Kind::kVelocity);
  const auto until = RigClock::now() + 10s;
  auto next = RigClock::now();
  while (RigClock::now() < until) {
    const auto r = b.driver.poll();
    ASSERT_TRUE(r) << r.error().message;
    check(*r);
    next += 20ms;
    b.loop.run_until([] { return false; }, next);
  }
  ASSERT_TRUE(b.driver.stop());
  const auto end = b.driver.wait_until_idle(with_check(check));
  ASSERT_TRUE(end) << end.error().message;  // NI from our own stop is no fault
  EXPECT_LE(check.worst_excess, 0.0);
  EXPECT_LE(check.worst_commanded_excess, 0.0);
  EXPECT_EQ(static_cast<double>(end->microsteps), b.stage.world_microsteps(1e9));
  EXPECT_NEAR(end->degrees, -90.0 * 10.0, 10.0);
  EXPECT_TRUE(b.stage.active_warnings() == (std::vector<std::string>{"WR", "NI"}));
}

TEST(ZaberDriver, StallMidRotationIsReportedAtTheNextPollAndLatchedUntilCleared) {
  StageBench b;
  ASSERT_TRUE(b.driver.identify());
  ASSERT_TRUE(b.driver.set_acceleration(180.0));
  ASSERT_TRUE(b.driver.move_revolutions(65, 90.0));
  const double stall_at = b.now_s() + 10.0 + 0.0071;  // between two polls
  sim::ZaberFaultConfig faults;
  faults.stall_at_s = stall_at;
  b.stage.set_faults(faults);
  std::vector<PositionReading> samples;
  WaitOptions w;
  w.on_sample = [&](const PositionReading& r) { samples.push_back(r); };
  const auto r = b.driver.wait_until_idle(w);
  ASSERT_FALSE(r);
  EXPECT_EQ(r.code(), TurntableErrc::kStalled);
  EXPECT_NE(r.error().message.find("(FS)"), std::string::npos) << r.error().message;
  EXPECT_NE(r.error().message.find("move rel 99840000"), std::string::npos);
  // Reported by the first poll after the stall: every sample accepted as good was requested
  // before it, and the report came within one poll period plus one exchange.
  ASSERT_FALSE(samples.empty());
  EXPECT_LE(seconds_since_start(samples.back().t_host - samples.back().uncertainty), stall_at);
  EXPECT_LE(b.now_s() - stall_at, 0.020 + 0.015);
  EXPECT_FALSE(b.stage.busy());
  // Latched: motion is refused without a byte sent, and the driver clears nothing by itself.
  const std::size_t sent = b.stage.executed().size();
  EXPECT_EQ(b.driver.move_velocity(10.0).code(), TurntableErrc::kStalled);
  EXPECT_EQ(b.driver.move_revolutions(1, 10.0).code(), TurntableErrc::kStalled);
  EXPECT_EQ(b.driver.poll().code(), TurntableErrc::kStalled);
  EXPECT_EQ(b.stage.executed().size(), sent);
  b.loop.run_for(10s);
  EXPECT_EQ(b.stage.active_warnings().front(), "FS");
  // The position stays readable; recovery only when told to.
  const auto here = b.driver.position();
  ASSERT_TRUE(here);
  EXPECT_EQ(here->microsteps, b.stage.counter());
  ASSERT_TRUE(b.driver.clear_warnings());
  EXPECT_FALSE(b.driver.latched_fault());
  ASSERT_TRUE(b.driver.move_revolutions(1, 90.0));
  const auto end = b.driver.wait_until_idle(WaitOptions{});
  ASSERT_TRUE(end) << end.error().message;
  EXPECT_EQ(end->microsteps, here->microsteps + kTurn);
}

TEST(ZaberDriver, StallAtAnAngleStopsTheRun) {
  sim::ZaberStageConfig stage;
  stage.faults.stall_at_deg = 400.0;
  StageBench b(stage);
  ASSERT_TRUE(b.driver.identify());
  ASSERT_TRUE(b.driver.move_revolutions(2, 180.0));
  const auto r = b.driver.wait_until_idle(WaitOptions{});
  EXPECT_EQ(r.code(), TurntableErrc::kStalled);
  const auto p = b.driver.position();
  ASSERT_TRUE(p);
  EXPECT_NEAR(p->degrees, 400.0, 0.001);
}

TEST(ZaberDriver, OverheatDisablesTheDriverUntilTheTemperatureIsNormal) {
  StageBench b;
  ASSERT_TRUE(b.driver.identify());
  ASSERT_TRUE(b.driver.move_velocity(90.0));
  sim::ZaberFaultConfig faults;
  faults.overheat = sim::FaultWindow{b.now_s() + 5.0, 3.0};
  b.stage.set_faults(faults);
  const auto r = b.driver.wait_until_idle(WaitOptions{});
  EXPECT_EQ(r.code(), TurntableErrc::kDriverDisabled);
  EXPECT_NE(r.error().message.find("stopped itself"), std::string::npos);
  // Still hot: clearing does not help, the fault stays latched.
  const auto c = b.driver.clear_warnings();
  EXPECT_EQ(c.code(), TurntableErrc::kDriverDisabled);
  EXPECT_NE(c.error().message.find("still active"), std::string::npos);
  EXPECT_EQ(b.driver.move_velocity(10.0).code(), TurntableErrc::kDriverDisabled);
  b.loop.run_for(4s);
  ASSERT_TRUE(b.driver.clear_warnings());
  EXPECT_TRUE(b.driver.move_velocity(10.0));
}

TEST(ZaberDriver, LowVoltageStopsTheRunAndTheDriverStopsTheStage) {
  StageBench b;
  ASSERT_TRUE(b.driver.identify());
  ASSERT_TRUE(b.driver.move_revolutions(10, 90.0));
  sim::ZaberFaultConfig faults;
  faults.low_voltage = sim::FaultWindow{b.now_s() + 3.0, 10.0};
  b.stage.set_faults(faults);
  const auto r = b.driver.wait_until_idle(WaitOptions{});
  EXPECT_EQ(r.code(), TurntableErrc::kSupplyVoltage);
  EXPECT_NE(r.error().message.find("stopped the stage"), std::string::npos) << r.error().message;
  EXPECT_EQ(b.stage.executed().back(), "stop");
  b.loop.run_for(2s);
  EXPECT_FALSE(b.stage.busy());
}

TEST(ZaberDriver, AlertsCatchAFaultThatPassedBetweenPolls) {
  StageBench b;
  ASSERT_TRUE(b.driver.identify());
  ASSERT_TRUE(b.driver.move_velocity(45.0));
  sim::ZaberFaultConfig faults;
  faults.low_voltage = sim::FaultWindow{b.now_s() + 0.3, 0.01};  // 10 ms dip, nobody polling
  b.stage.set_faults(faults);
  b.loop.run_for(1s);
  const auto r = b.driver.poll();
  EXPECT_EQ(r.code(), TurntableErrc::kSupplyVoltage);
  EXPECT_GE(b.driver.stats().alerts, 1u);
}

TEST(ZaberDriver, MissingRepliesTimeOutAndRetryWithinBounds) {
  StageBench b;
  ASSERT_TRUE(b.driver.identify());
  b.stage.drop_next_replies(2);
  auto t0 = RigClock::now();
  auto p = b.driver.position();
  ASSERT_TRUE(p) << p.error().message;
  EXPECT_EQ(b.driver.stats().retries, 2u);
  EXPECT_EQ(b.driver.stats().timeouts, 2u);
  EXPECT_GE(secs(RigClock::now() - t0), 0.4);
  EXPECT_LE(secs(RigClock::now() - t0), 0.4 + 0.01);
  b.stage.drop_next_replies(3);
  t0 = RigClock::now();
  p = b.driver.position();
  EXPECT_EQ(p.code(), TurntableErrc::kTimeout);
  EXPECT_NE(p.error().message.find("3 attempts"), std::string::npos) << p.error().message;
  EXPECT_LE(secs(RigClock::now() - t0), 3 * 0.2 + 0.001);
}

TEST(ZaberDriver, LateRepliesAreStraysAndNeverAnswerTheRetry) {
  StageBench b;
  ASSERT_TRUE(b.driver.identify());
  ASSERT_TRUE(b.driver.move_velocity(90.0));
  b.loop.run_for(2s);
  b.stage.delay_next_replies(1, 300ms);  // the first answer comes after the retry's
  const auto p = b.driver.position();
  ASSERT_TRUE(p);
  // The retry's reply: sampled after the first request's deadline.
  EXPECT_GT(seconds_since_start(p->t_host - p->uncertainty), 2.0 + 0.2);
  EXPECT_LE(std::abs(static_cast<double>(p->microsteps) -
                     b.stage.world_microsteps(seconds_since_start(p->t_host))),
            90.0 / kM * secs(p->uncertainty) + 1.0);
  b.loop.run_for(200ms);
  ASSERT_TRUE(b.driver.position());
  EXPECT_EQ(b.driver.stats().stray_replies, 1u);
}

TEST(ZaberDriver, BadChecksumsAreDiscardedAndRetried) {
  StageBench b;
  ASSERT_TRUE(b.driver.identify());
  b.stage.break_next_checksums(2);
  const auto p = b.driver.position();
  ASSERT_TRUE(p);
  EXPECT_EQ(b.driver.stats().discarded_lines, 2u);
  EXPECT_EQ(b.driver.stats().retries, 2u);
  EXPECT_EQ(p->microsteps, b.stage.counter());
}

TEST(ZaberDriver, LostMoveRelReplyIsQueriedNotResent) {
  StageBench b;
  ASSERT_TRUE(b.driver.identify());
  const auto start = b.driver.position();
  b.stage.drop_reply_to("move rel");
  ASSERT_TRUE(b.driver.move_revolutions(2, 180.0));
  EXPECT_EQ(b.driver.stats().lost_motion_replies, 1u);
  EXPECT_EQ(b.driver.stats().motion_resends, 0u);
  EXPECT_EQ(count_prefix(b.stage.executed(), "move rel"), 1u);
  EXPECT_GE(secs(b.driver.commanded_motion().start_uncertainty), 0.1);  // honest about it
  const auto end = b.driver.wait_until_idle(WaitOptions{});
  ASSERT_TRUE(end) << end.error().message;
  EXPECT_EQ(end->microsteps, start->microsteps + 2 * kTurn);
  // A short move is over by the time of the query: idle at the target counts as done.
  b.stage.drop_reply_to("move rel");
  ASSERT_TRUE(b.driver.move_relative(1.0, 90.0));
  EXPECT_EQ(count_prefix(b.stage.executed(), "move rel"), 2u);
  const auto end2 = b.driver.wait_until_idle(WaitOptions{});
  ASSERT_TRUE(end2);
  EXPECT_EQ(end2->microsteps, end->microsteps + std::llround(1.0 / kM));
}

TEST(ZaberDriver, LostMoveRelCommandIsSentAgainOnlyWhenProvenUnexecuted) {
  StageBench b;
  ASSERT_TRUE(b.driver.identify());
  const auto start = b.driver.position();
  b.stage.lose_next_command("move rel");
  ASSERT_TRUE(b.driver.move_revolutions(1, 90.0));
  EXPECT_EQ(b.driver.stats().motion_resends, 1u);
  EXPECT_EQ(count_prefix(b.stage.executed(), "move rel"), 1u);
  const auto end = b.driver.wait_until_idle(WaitOptions{});
  ASSERT_TRUE(end);
  EXPECT_EQ(end->microsteps, start->microsteps + kTurn);
}

TEST(ZaberDriver, LostHomeReplyIsResolvedByStatus) {
  sim::ZaberStageConfig stage;
  stage.power_up_microsteps = 300000;
  StageBench b(stage);
  ASSERT_TRUE(b.driver.identify());
  b.stage.drop_reply_to("home");
  ASSERT_TRUE(b.driver.home(WaitOptions{}));
  EXPECT_EQ(count_prefix(b.stage.executed(), "home"), 1u);
  EXPECT_EQ(b.driver.stats().lost_motion_replies, 1u);
  EXPECT_TRUE(b.stage.homed());
}

TEST(ZaberDriver, GarbledBytesNeverProduceAWrongPosition) {
  zaber::DriverConfig config;
  config.max_attempts = 6;
  const LineFaults noise{0.001, 0.0005};
  StageBench b({}, config, zaber_line(noise, noise, 3));
  ASSERT_TRUE(b.driver.identify());
  ASSERT_TRUE(b.driver.set_acceleration(180.0));
  const auto start = b.driver.position();
  ASSERT_TRUE(start);
  TruthCheck check{b, 90.0 / kM * (1.0 + 1e-6)};
  const double t0 = b.now_s();
  ASSERT_TRUE(b.driver.move_revolutions(5, 90.0));
  const auto end = b.driver.wait_until_idle(with_check(check));
  ASSERT_TRUE(end) << end.error().message;
  EXPECT_EQ(end->microsteps, start->microsteps + 5 * kTurn);
  EXPECT_LE(check.worst_excess, 0.0);
  const auto& s = b.driver.stats();
  // 50 Hz read-backs whenever the line let them through: each corrupted exchange costs one reply
  // timeout (200 ms, ten poll periods) before its retry.
  const double clear_s = b.now_s() - t0 - static_cast<double>(s.timeouts) * 0.2;
  EXPECT_GT(static_cast<double>(check.samples), 0.8 * clear_s / 0.02);
  EXPECT_GT(check.samples, 300u);
  EXPECT_GT(s.discarded_lines + s.timeouts, 10u);  // the noise was real
  EXPECT_GT(s.retries, 10u);
}

TEST(ZaberDriver, UnwrapsCyclicPositionsIntoWholeTurns) {
  sim::ZaberStageConfig stage;
  stage.wrap_position = true;
  zaber::DriverConfig config;
  config.position_cycle_microsteps = kTurn;
  StageBench b(stage, config);
  ASSERT_TRUE(b.driver.identify());
  const auto start = b.driver.position();
  ASSERT_TRUE(start);
  std::int64_t last = start->microsteps;
  bool monotonic = true;
  WaitOptions w;
  w.on_sample = [&](const PositionReading& r) {
    monotonic = monotonic && r.microsteps >= last;
    last = r.microsteps;
  };
  ASSERT_TRUE(b.driver.move_revolutions(3, 180.0));
  const auto end = b.driver.wait_until_idle(w);
  ASSERT_TRUE(end) << end.error().message;
  EXPECT_TRUE(monotonic);
  EXPECT_EQ(end->microsteps, start->microsteps + 3 * kTurn);
  EXPECT_EQ(b.stage.counter(), start->microsteps);  // the device itself reads modulo a turn
}

TEST(ZaberDriver, RejectionsAreTypedErrorsNamingTheReason) {
  StageBench b;
  ASSERT_TRUE(b.driver.identify());
  auto r = b.driver.request("frobnicate", 1, true);
  EXPECT_EQ(r.code(), TurntableErrc::kRejected);
  EXPECT_NE(r.error().message.find("BADCOMMAND (unknown command)"), std::string::npos)
      << r.error().message;
  EXPECT_NE(r.error().message.find("sim:zaber device 1"), std::string::npos);
  r = b.driver.request("get deviceid", 1, true);
  EXPECT_NE(r.error().message.find("DEVICEONLY"), std::string::npos);
  r = b.driver.request("get pos", 2, true);
  EXPECT_NE(r.error().message.find("BADAXIS"), std::string::npos);
  // A reject is an answer, not a timeout: never retried as such, but confirmed by one more send
  // (line noise can turn a good command into a rejected one).
  EXPECT_EQ(b.driver.stats().retries, 0u);
  EXPECT_EQ(b.driver.stats().reject_confirmations, 3u);
  EXPECT_EQ(count_prefix(b.stage.executed(), "frobnicate"), 0u);
  const auto v = b.driver.request("get system.voltage", 0, true);
  ASSERT_TRUE(v);
  EXPECT_EQ(v->reply.data, "24.0");
}

TEST(ZaberDriver, ALinkThatGoesAwayIsATransportError) {
  StageBench b;
  ASSERT_TRUE(b.driver.identify());
  b.pipe.lose_link(10s, LinkLossKind::kDisconnect);
  const auto p = b.driver.position();
  EXPECT_EQ(p.code(), TurntableErrc::kTransport);
  b.pipe.restore_link();
  const auto q = b.driver.position();
  EXPECT_TRUE(q) << q.error().message;
}

TEST(ZaberDriver, ConfigErrorsNameTheField) {
  test::VirtualTime vt;
  EventLoop loop;
  MemoryPipe pipe(loop, zaber_line());
  auto host = pipe.host_end();
  zaber::DriverConfig config;
  config.degrees_per_microstep = 0.0;
  try {
    zaber::ZaberDriver d(loop, *host, config);
    FAIL() << "accepted a zero degrees_per_microstep";
  } catch (const std::invalid_argument& e) {
    EXPECT_NE(std::string(e.what()).find("degrees_per_microstep"), std::string::npos);
  }
}

}  // namespace
}  // namespace imurig::rig
