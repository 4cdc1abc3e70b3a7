// The simulated Zaber stage, device side: trajectory model, grammar, reject reasons, warnings
// and their clearing rules, fault injection, and the TableAngleSource it offers the world.
#include <gtest/gtest.h>

#include <cmath>

#include "estimators/types.hpp"
#include "rig/devices/turntable/zaber_errors.hpp"
#include "rig/sim/turntable_world.hpp"
#include "tests/rig/turntable/turntable_test_support.hpp"

namespace imurig::rig {
namespace {

using namespace std::chrono_literals;
using sim::zaber::StageTrajectory;
using test::RawStage;

constexpr double kStageDegPerMicrostep = 0.000234375;  // degrees per microstep

TEST(StageTrajectory, TrapezoidEndsExactlyOnTarget) {
  StageTrajectory t(1000.0);
  const double vmax = 76800.0;    // 18 °/s in microsteps/s
  const double accel = 768000.0;  // 180 °/s²
  t.move_to(2.0, 1000.0 + 13 * 1536000.0, vmax, accel);
  ASSERT_EQ(t.segments().size(), 3u);
  const auto end = *t.planned_end();
  EXPECT_EQ(t.at(end).p, 1000.0 + 13 * 1536000.0);  // exactly, not approximately
  EXPECT_EQ(t.at(end + 100.0).p, 1000.0 + 13 * 1536000.0);
  EXPECT_EQ(t.at(1.0).p, 1000.0);
  EXPECT_NEAR(t.at(2.0 + 0.05).v, accel * 0.05, 1e-6);
  EXPECT_NEAR(t.at(50.0).v, vmax, 1e-9);
  // Duration: ramps of vmax/a each, cruise for the rest.
  const double d = 13 * 1536000.0;
  EXPECT_NEAR(end - 2.0, vmax / accel + d / vmax, 1e-9);
  // Continuity at the joins.
  for (const auto& s : t.segments()) {
    EXPECT_NEAR(t.at(s.t0 - 1e-9).p, t.at(s.t0 + 1e-9).p, 1e-3);
    EXPECT_NEAR(t.at(s.t0 - 1e-9).v, t.at(s.t0 + 1e-9).v, 1e-2);
  }
  EXPECT_FALSE(t.moving_at(end));
  EXPECT_TRUE(t.moving_at(end - 1e-6));
}

TEST(StageTrajectory, ShortMovesAreTrianglesAndMovesFromMotionReplan) {
  StageTrajectory t;
  t.move_to(0.0, 100.0, 1e6, 1e4);  // too short to reach 1e6
  ASSERT_EQ(t.segments().size(), 2u);
  EXPECT_NEAR(t.segments()[0].v1, std::sqrt(100.0 * 1e4), 1e-9);
  EXPECT_EQ(t.at(*t.planned_end()).p, 100.0);
  // Moving away from a new target: decelerate, reverse, arrive exactly.
  StageTrajectory r;
  r.run_at(0.0, 5000.0, 1e4);
  r.move_to(2.0, 0.0, 8000.0, 1e4);
  const double end = *r.planned_end();
  EXPECT_EQ(r.at(end).p, 0.0);
  double max_p = 0.0;
  for (double x = 2.0; x < end; x += 1e-3) max_p = std::max(max_p, r.at(x).p);
  EXPECT_GT(max_p, r.at(2.0).p);  // it went on a little while braking
  // Faster than the new speed limit: slow down, cruise, arrive.
  StageTrajectory f;
  f.run_at(0.0, 9000.0, 1e4);
  f.move_to(1.0, 1e5, 3000.0, 1e4);
  EXPECT_NEAR(f.at(1.0 + 0.6 + 0.01).v, 3000.0, 1e-9);
  EXPECT_EQ(f.at(*f.planned_end()).p, 1e5);
}

TEST(StageTrajectory, StopLandsOnAnIntegerAndHaltStopsAtOnce) {
  StageTrajectory t;
  t.run_at(0.0, 76800.0, 768000.0);
  EXPECT_TRUE(std::isinf(*t.planned_end()));
  EXPECT_NEAR(t.at(10.0).p, 76800.0 * 10.0 - 76800.0 * 0.1 / 2.0, 1e-6);
  t.stop(10.0 + 1.0 / 3.0, 768000.0);
  const double end = *t.planned_end();
  EXPECT_NEAR(end - (10.0 + 1.0 / 3.0), 0.1, 1e-6);
  const double p = t.at(end).p;
  EXPECT_EQ(p, std::round(p));
  // History before the stop is unchanged by it.
  EXPECT_NEAR(t.at(10.0).p, 76800.0 * 10.0 - 76800.0 * 0.1 / 2.0, 1e-6);
  t.run_at(20.0, -76800.0, 768000.0);
  t.halt(21.0);
  EXPECT_FALSE(t.moving_at(21.0));
  EXPECT_EQ(t.at(30.0).p, t.at(21.0).p);
}

TEST(StageTrajectory, FindsCrossings) {
  StageTrajectory t;
  t.move_to(1.0, 10000.0, 1000.0, 1000.0);
  const auto c = t.first_crossing(0.0, 5000.0);
  ASSERT_TRUE(c);
  EXPECT_NEAR(t.at(*c).p, 5000.0, 1e-6);
  EXPECT_FALSE(t.first_crossing(0.0, 20000.0));
  EXPECT_FALSE(t.first_crossing(*c + 1.0, 5000.0));
}

TEST(ZaberStageSim, PowersUpUnreferencedAndHomesToTheSensor) {
  sim::ZaberStageConfig config;
  config.power_up_microsteps = 100000;  // the table stands 23.4° past the home sensor
  RawStage s(config);
  zaber::Reply r = s.ask("/1 1 warnings");
  EXPECT_EQ(r.warning, "WR");
  EXPECT_EQ(r.data, "01 WR");
  EXPECT_EQ(s.ask("/1 1 get pos").data, "0");
  r = s.ask("/1 1 home");
  EXPECT_TRUE(r.accepted);
  EXPECT_TRUE(r.busy);
  s.loop.run_for(5s);
  r = s.ask("/1 1 get pos");
  EXPECT_FALSE(r.busy);
  EXPECT_EQ(r.warning, "--");
  EXPECT_EQ(r.data, "0");
  EXPECT_TRUE(s.stage.homed());
  EXPECT_EQ(s.stage.world_microsteps(s.stage.motion_end_s()), 0.0);
  EXPECT_EQ(s.stage.state(100.0).angle_rad, 0.0);
}

TEST(ZaberStageSim, RejectsWithTheReferenceReasons) {
  RawStage s;
  auto reason = [&](const std::string& cmd) {
    const zaber::Reply r = s.ask(cmd);
    EXPECT_FALSE(r.accepted) << cmd;
    return r.data;
  };
  EXPECT_EQ(reason("/1 1 frobnicate"), "BADCOMMAND");
  EXPECT_EQ(reason("/1 1 get nosuchsetting"), "BADCOMMAND");
  EXPECT_EQ(reason("/1 2 get pos"), "BADAXIS");
  EXPECT_EQ(reason("/1 1 get deviceid"), "DEVICEONLY");
  EXPECT_EQ(reason("/1 1 move vel 9999999"), "BADDATA");  // above maxspeed
  EXPECT_EQ(reason("/1 1 move vel fast"), "BADDATA");
  EXPECT_EQ(reason("/1 1 move rel 99999999999"), "BADDATA");
  EXPECT_EQ(reason("/1 1 set maxspeed 0"), "BADDATA");
  EXPECT_EQ(reason("/1 1 set accel 999999"), "BADDATA");
  EXPECT_EQ(reason("/1 1 set resolution 128"), "BADDATA");
  EXPECT_EQ(reason("/1 1 123 get pos"), "BADMESSAGEID");
  // Not addressed to this device: silence. Broadcast: it answers.
  EXPECT_TRUE(s.exchange("/2 1 get pos\n").empty());
  const zaber::Reply all = s.ask("/get deviceid");
  EXPECT_TRUE(all.accepted);
  EXPECT_EQ(all.device, 1);
  EXPECT_EQ(all.data, "60001");
  EXPECT_EQ(s.ask("/1 1 42 get maxspeed").message_id, 42);
  EXPECT_EQ(s.ask("/1 1 42 get maxspeed").data, "2516582");
  EXPECT_EQ(s.ask("/1 0 get system.voltage").data, "24.0");
}

TEST(ZaberStageSim, StopDeceleratesBusyAndSetsNi) {
  RawStage s;
  EXPECT_TRUE(s.ask("/1 1 move vel 125829").busy);  // 18 °/s
  s.loop.run_for(2s);
  const zaber::Reply r = s.ask("/1 1 stop");
  EXPECT_TRUE(r.accepted);
  EXPECT_TRUE(r.busy);  // decelerating
  s.loop.run_for(200ms);
  const zaber::Reply after = s.ask("/1 1 warnings");
  EXPECT_FALSE(after.busy);
  EXPECT_EQ(after.data, "02 WR NI");
  const double p = s.stage.world_microsteps(1e6);
  EXPECT_EQ(p, std::round(p));
  EXPECT_EQ(static_cast<double>(s.stage.counter()), p);
  EXPECT_TRUE(s.ask("/1 1 warnings clear").accepted);
  EXPECT_EQ(s.ask("/1 1 warnings").data, "01 WR");
  // estop stops at once.
  s.ask("/1 1 move vel -125829");
  s.loop.run_for(1s);
  EXPECT_FALSE(s.ask("/1 1 estop").busy);
}

TEST(ZaberStageSim, StallLatchesUntilClearedAndBlocksMotion) {
  RawStage s;
  s.ask("/1 1 move vel 629146");  // 90 °/s
  s.loop.run_for(1s);
  s.stage.stall_now();
  zaber::Reply r = s.ask("/1 1 get pos");
  EXPECT_FALSE(r.busy);
  EXPECT_EQ(r.warning, "FS");
  const std::int64_t stopped = s.stage.counter();
  s.loop.run_for(1s);
  EXPECT_EQ(s.stage.counter(), stopped);
  r = s.ask("/1 1 move rel 1000");
  EXPECT_FALSE(r.accepted);
  EXPECT_EQ(r.data, "STATUSBUSY");
  EXPECT_EQ(r.warning, "FS");
  EXPECT_TRUE(s.ask("/1 1 stop").accepted);  // stopping is always allowed
  r = s.ask("/1 1 warnings clear");
  EXPECT_EQ(r.data, "02 FS WR");  // what was active before the clear
  EXPECT_EQ(s.ask("/1 1 warnings").data, "01 WR");
  EXPECT_TRUE(s.ask("/1 1 move rel 1000").accepted);
}

TEST(ZaberStageSim, ConditionFlagsClearOnlyWithTheirCondition) {
  RawStage s;
  s.ask("/1 1 home");
  s.ask("/1 1 move vel 629146");
  s.stage.set_overheated(true);
  zaber::Reply r = s.ask("/1 1 warnings");
  EXPECT_FALSE(r.busy);  // driver disabled: the axis stopped
  EXPECT_EQ(r.data, "02 FD WT");
  EXPECT_EQ(s.ask("/1 0 get system.temperature").data, "88.0");
  s.ask("/1 1 warnings clear");
  EXPECT_EQ(s.ask("/1 1 warnings").data, "02 FD WT");
  EXPECT_EQ(s.ask("/1 1 move vel 1000").data, "STATUSBUSY");
  s.stage.set_overheated(false);
  EXPECT_EQ(s.ask("/1 1 warnings").data, "00");
  s.stage.set_supply_voltage(9.5);
  r = s.ask("/1 1 move vel 1000");
  EXPECT_TRUE(r.accepted);  // WV is a warning: the stage keeps working
  EXPECT_EQ(r.warning, "WV");
  EXPECT_EQ(s.ask("/1 0 get system.voltage").data, "9.5");
  s.ask("/1 1 warnings clear");
  EXPECT_EQ(s.ask("/1 1 warnings").data, "01 WV");
  s.stage.set_supply_voltage(24.0);
  s.ask("/1 1 warnings clear");
  EXPECT_EQ(s.ask("/1 1 warnings").data, "00");
}

TEST(ZaberStageSim, TimedFaultsFireOnTheRigClock) {
  sim::ZaberStageConfig config;
  config.faults.stall_at_s = 3.0;
  config.faults.overheat = sim::FaultWindow{10.0, 2.0};
  config.faults.low_voltage = sim::FaultWindow{20.0, 1.0};
  RawStage s(config);
  s.ask("/1 1 move vel 629146");
  s.loop.run_for(4s);
  EXPECT_FALSE(s.stage.busy());
  EXPECT_EQ(s.stage.motion_end_s(), 3.0);  // halted at the stall, on the dot
  s.ask("/1 1 warnings clear");
  s.loop.run_for(7s);  // t = 11.1
  EXPECT_EQ(s.stage.active_warnings(), (std::vector<std::string>{"FD", "WT", "WR"}));
  s.loop.run_for(2s);  // t = 13.1
  EXPECT_EQ(s.stage.active_warnings(), (std::vector<std::string>{"WR"}));
  s.loop.run_for(7500ms);  // t = 20.6
  EXPECT_EQ(s.stage.active_warnings(), (std::vector<std::string>{"WV", "WR"}));
  s.loop.run_for(1s);
  EXPECT_EQ(s.stage.active_warnings(), (std::vector<std::string>{"WR"}));
}

TEST(ZaberStageSim, StallAtAnAngle) {
  sim::ZaberStageConfig config;
  config.faults.stall_at_deg = 45.0;
  RawStage s(config);
  s.ask("/1 1 move rel 1536000");  // one turn at maxspeed
  s.loop.run_for(5s);
  EXPECT_EQ(s.stage.active_warnings().front(), "FS");
  EXPECT_NEAR(static_cast<double>(s.stage.counter()) * kStageDegPerMicrostep, 45.0, 1e-3);
}

TEST(ZaberStageSim, ChecksumsAndAlertsWhenSwitchedOn) {
  RawStage s;
  // A command whose checksum fails is ignored: no reply at all.
  EXPECT_TRUE(s.exchange("/1 1 get pos:AD\n").empty());
  EXPECT_EQ(s.exchange("/1 1 get pos:AC\n").size(), 1u);
  EXPECT_TRUE(s.ask("/1 0 set comm.checksum 1").accepted);
  const auto lines = s.exchange("/1 1 get pos\n");
  ASSERT_EQ(lines.size(), 1u);
  EXPECT_TRUE(zaber::parse_device_line(lines[0], zaber::ChecksumPolicy::kRequired).ok());
  s.ask("/1 0 set comm.alert 1");
  s.exchange("/1 1 move rel 1000\n");
  const auto alert = s.exchange("", 1s);
  ASSERT_EQ(alert.size(), 1u);
  EXPECT_EQ(alert[0].substr(0, 13), "!01 1 IDLE WR");
  // Stage-level reply faults.
  s.stage.break_next_checksums(1);
  const auto broken = s.exchange("/1 1 get pos\n");
  ASSERT_EQ(broken.size(), 1u);
  EXPECT_EQ(zaber::parse_device_line(broken[0], zaber::ChecksumPolicy::kRequired).error,
            zaber::ParseError::kBadChecksum);
  s.stage.drop_next_replies(1);
  EXPECT_TRUE(s.exchange("/1 1 get pos\n").empty());
  EXPECT_EQ(s.stage.stats().replies_dropped, 1u);
}

TEST(ZaberStageSim, SystemResetRestoresPowerUpState) {
  RawStage s;
  s.ask("/1 1 home");
  s.ask("/1 1 set maxspeed 1000");
  EXPECT_EQ(s.ask("/1 1 system reset").data, "DEVICEONLY");
  EXPECT_TRUE(s.ask("/1 system reset").accepted);
  EXPECT_EQ(s.ask("/1 1 warnings").data, "01 WR");
  EXPECT_EQ(s.ask("/1 1 get maxspeed").data, "2516582");
}

TEST(ZaberStageSim, WrapsPositionOnCyclicStages) {
  sim::ZaberStageConfig config;
  config.wrap_position = true;
  RawStage s(config);
  s.ask("/1 1 move rel -1000");
  s.loop.run_for(1s);
  EXPECT_EQ(s.ask("/1 1 get pos").data, "1535000");
  EXPECT_EQ(s.ask("/1 1 get limit.cycle.dist").data, "1536000");
  s.ask("/1 1 move abs 1000");  // the near way round: +2000 microsteps
  s.loop.run_for(1s);
  EXPECT_EQ(s.ask("/1 1 get pos").data, "1000");
  EXPECT_EQ(s.stage.world_microsteps(1e6), 1000.0);
}

TEST(ZaberStageSim, IsTheWorldsTableAngleSource) {
  RawStage s;
  s.ask("/1 1 set accel 126");
  s.ask("/1 1 move vel 629146");  // 90 °/s
  s.loop.run_for(3s);
  const double t = 2.0;
  const sim::TableState st = s.stage.state(t);
  const double rate = 629146 / 1.6384 * kStageDegPerMicrostep * kDegToRad;
  EXPECT_NEAR(st.rate_rad_s, rate, 1e-12);
  EXPECT_NEAR(st.angle_rad, s.stage.world_microsteps(t) * kStageDegPerMicrostep * kDegToRad, 1e-12);
  EXPECT_TRUE(std::isinf(s.stage.motion_end_s()));
  // A simulated IMU's world senses the same motion.
  sim::TurntableWorld world(sim::WorldConfig{}, s.stage);
  EXPECT_NEAR(world.table_state(t).rate_rad_s, rate, 1e-12);
  EXPECT_NEAR(world.state(t).omega_b.norm(), rate, 1e-9);
}

}  // namespace
}  // namespace imurig::rig
