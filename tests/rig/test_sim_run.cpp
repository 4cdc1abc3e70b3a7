#include <gtest/gtest.h>

#include <cmath>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <sstream>
#include <stdexcept>
#include <string>

#include "estimators/param_binder.hpp"
#include "estimators/quaternion.hpp"
#include "estimators/sensor_noise.hpp"
#include "rig/sim/sim_profiles.hpp"
#include "rig/sim/simulated_run.hpp"
#include "tests/rig/sim_test_support.hpp"

namespace imurig::sim {
namespace {

using test::kTableAccel;

using test::noise_free;

TEST(SimRun, TruthMatchesWorldAndSamples) {
  SimConfig cfg = make_sim_config(SimProfile::kPaper);
  cfg.record_s = 20.0;
  const ScriptedProfile p({ProfilePhase::rest(5.0), ProfilePhase::rotate_for(kPi / 2, 10.0)},
                          kTableAccel);
  const SimulatedRun run = simulate_run(cfg, p, 2);
  ASSERT_EQ(run.truth.size(), 2000u);
  ASSERT_EQ(run.recording.gyr.size(), 2000u);
  ASSERT_EQ(run.recording.acc.size(), 2000u);
  ASSERT_EQ(run.recording.mag.size(), 800u);
  ASSERT_EQ(run.registers.size(), 4800u);
  EXPECT_DOUBLE_EQ(run.motion_start_s, 5.0);
  EXPECT_NEAR(run.motion_end_s, 15.0, 1e-12);
  EXPECT_EQ(run.motion_start_ns, 5'000'000'000);
  std::size_t moving = 0;
  for (std::size_t k = 0; k < run.truth.size(); ++k) {
    const TruthSample& t = run.truth[k];
    ASSERT_EQ(t.t_ns, static_cast<std::int64_t>(k) * 10'000'000);
    ASSERT_EQ(run.recording.gyr[k].t_ns, t.t_ns);
    ASSERT_EQ(run.recording.acc[k].t_ns, t.t_ns);
    const WorldState w = run.truth_at_module(t.t_ns);
    ASSERT_EQ(w.q_wb.coeffs(), t.q_wb.coeffs());
    ASSERT_EQ(w.accel_w, t.accel_w);
    ASSERT_EQ(w.table.rate_rad_s, t.table_rate_rad_s);
    ASSERT_EQ(t.in_motion, t.t_world_s >= run.motion_start_s && t.t_world_s < run.motion_end_s)
        << t.t_world_s;
    moving += t.in_motion;
  }
  EXPECT_NEAR(static_cast<double>(moving), 1000.0, 1.0);
  // Registers are in time order and, within a tick, in register order acc, mag, gyr.
  for (std::size_t i = 1; i < run.registers.size(); ++i) {
    const RegisterSample& a = run.registers[i - 1];
    const RegisterSample& b = run.registers[i];
    ASSERT_TRUE(a.t_ns < b.t_ns || (a.t_ns == b.t_ns && a.sensor < b.sensor)) << i;
  }
}

TEST(SimRun, NoiseFreeSamplesEqualTruthWithinHalfAnLsb) {
  SimConfig cfg = noise_free(make_sim_config(SimProfile::kPaper));
  cfg.record_s = 20.0;
  const ScriptedProfile p({ProfilePhase::rest(2.0), ProfilePhase::rotate_for(-2.0 * kPi, 15.0)},
                          kTableAccel);
  const SimulatedRun run = simulate_run(cfg, p, 3);
  double fig7_sq = 0.0;
  for (std::size_t k = 0; k < run.truth.size(); ++k) {
    const WorldState w = run.truth_at_module(run.truth[k].t_ns);
    const Vec3 dg = run.recording.gyr[k].v - w.omega_b;
    const Vec3 da = run.recording.acc[k].v - w.specific_force_b;
    ASSERT_LE(dg.cwiseAbs().maxCoeff(), 0.5 * kGyroLsbRadS * (1 + 1e-9));
    ASSERT_LE(da.cwiseAbs().maxCoeff(), 0.5 * kAccLsbMps2 * (1 + 1e-9));
    // The paper's Fig. 7 quantity: R f_B + g is the container-frame acceleration.
    const Vec3 a_est = w.q_wb * run.recording.acc[k].v + gravity_world();
    fig7_sq += (a_est - run.truth[k].accel_w).squaredNorm();
  }
  EXPECT_LT(std::sqrt(fig7_sq / static_cast<double>(run.truth.size())), kAccLsbMps2);
  for (const TriadSample& m : run.recording.mag) {
    const WorldState w = run.truth_at_module(m.t_ns);  // ideal: fresh sample at the read
    ASSERT_LE((m.v - w.field_b_uT).cwiseAbs().maxCoeff(), 0.5 * kMagLsbUt * (1 + 1e-9));
  }
  // 360 °/s at r = 0.1 m: ω² r = 3.95 m/s² of centripetal acceleration.
  EXPECT_NEAR(run.truth[1000].accel_w.norm(), 4.0 * kPi * kPi * 0.1, 1e-9);
}

TEST(SimRun, ModuleClockErrorMapsTicksToWorldTime) {
  SimConfig cfg = make_sim_config(SimProfile::kRealistic);
  cfg.record_s = 10.0;
  cfg.imu.module_clock.offset_s = 0.25;
  const ScriptedProfile p({ProfilePhase::rest(20.0)});
  const SimulatedRun run = simulate_run(cfg, p, 4);
  for (std::size_t k = 0; k < run.truth.size(); k += 97) {
    const double expected = static_cast<double>(k) * 0.01 / (1.0 + 30e-6) + 0.25;
    ASSERT_NEAR(run.truth[k].t_world_s, expected, 1e-12);
  }
  EXPECT_NEAR(run.world_time_s(10'000'000'000), 10.0 / (1.0 + 30e-6) + 0.25, 1e-12);
}

TEST(SimRun, AllPaperScenariosGenerateFullRecords) {
  const SimConfig cfg = make_sim_config(SimProfile::kPaper);
  for (const Scenario& sc : paper_scenarios()) {
    const ScriptedProfile p = scenario_profile(sc, cfg);
    const SimulatedRun run = simulate_run(cfg, p, 100 + static_cast<std::uint64_t>(sc.id));
    EXPECT_EQ(run.recording.gyr.size(), 60000u) << sc.id;
    EXPECT_EQ(run.recording.acc.size(), 60000u) << sc.id;
    EXPECT_EQ(run.recording.mag.size(), 24000u) << sc.id;
    const double motion_s = sc.revolutions * 360.0 / sc.rate_dps + sc.rate_dps / 180.0;
    std::size_t moving = 0;
    for (const TruthSample& t : run.truth) moving += t.in_motion;
    EXPECT_NEAR(static_cast<double>(moving), motion_s * 100.0, 1.0) << sc.id;
    // The table ends where it started, modulo whole turns.
    EXPECT_NEAR(std::remainder(run.truth.back().table_angle_rad, 2.0 * kPi), 0.0, 1e-9);
    // At the highest rate the gyro z stays below its ±500 °/s range: no saturation.
    double max_rate = 0.0;
    for (const TriadSample& g : run.recording.gyr) max_rate = std::max(max_rate, g.v.norm());
    EXPECT_NEAR(max_rate * kRadToDeg, sc.rate_dps, 1.0) << sc.id;
  }
}

TEST(SimRun, ProfilesAndScenarios) {
  SimConfig paper = make_sim_config();
  EXPECT_EQ(paper.profile_name, "paper");
  EXPECT_EQ(paper.imu.gyro.white_density, paper_noise().gyro_white);
  EXPECT_EQ(paper.imu.gyro.bias_walk_density, paper_noise().gyro_bias_walk);
  EXPECT_EQ(paper.imu.acc.white_density, paper_noise().acc_white);
  EXPECT_EQ(paper.imu.acc.bias_walk_density, Vec3::Zero());
  EXPECT_EQ(paper.imu.mag.timing, MagTiming::kIdeal);
  EXPECT_EQ(paper.imu.mag.white_sigma_uT, 0.3);
  EXPECT_EQ(paper.world.b0_world_uT, Vec3(5.0, 8.0, 18.5));
  EXPECT_EQ(paper.world.radius_m, 0.10);
  EXPECT_EQ(paper.record_s, 600.0);
  EXPECT_EQ(paper.rest_before_s, 100.0);

  const SimConfig real = make_sim_config(parse_sim_profile("realistic"));
  EXPECT_EQ(real.profile_name, "realistic");
  EXPECT_EQ(real.imu.mag.timing, MagTiming::kChipClock);
  EXPECT_EQ(real.imu.mag.delay_s, 0.010);
  EXPECT_EQ(real.imu.mag.hard_iron_uT, Vec3(12.0, -7.0, 20.0));
  EXPECT_EQ(real.imu.module_clock.ppm, 30.0);
  EXPECT_NEAR(attitude_angle(real.world.q_world_table, Quat::Identity()), 0.2 * kDegToRad, 1e-12);
  EXPECT_THROW(parse_sim_profile("ideal"), std::invalid_argument);
  // A default-constructed config is the paper profile.
  SimConfig def;
  def.record_s = paper.record_s = 5.0;
  const ScriptedProfile p({ProfilePhase::rest(1.0), ProfilePhase::rotate_for(1.0, 3.0)},
                          kTableAccel);
  EXPECT_EQ(simulate_run(def, p, 9).registers, simulate_run(paper, p, 9).registers);
  EXPECT_EQ(to_string(SimProfile::kRealistic), "realistic");

  const auto& sc = paper_scenarios();
  const double rates[] = {18, 36, 90, 180, 270, 360};
  const double revs[] = {13, 25, 65, 120, 180, 220};
  for (std::size_t i = 0; i < 6; ++i) {
    EXPECT_EQ(sc[i].id, static_cast<int>(i) + 1);
    EXPECT_EQ(sc[i].rate_dps, rates[i]);
    EXPECT_EQ(sc[i].revolutions, revs[i]);
  }
}

TEST(SimRun, ParamBinderOverridesMagDelay) {
  SimConfig cfg = make_sim_config(SimProfile::kRealistic);
  est::ParamBinder b;
  bind_params(cfg, b);
  b.set("mag.delay_s", "0.025");
  b.set("world.b0_uT", "20,0,45");
  b.set("module_clock.ppm", "-12.5");
  EXPECT_EQ(cfg.imu.mag.delay_s, 0.025);
  EXPECT_EQ(cfg.world.b0_world_uT, Vec3(20.0, 0.0, 45.0));
  EXPECT_EQ(cfg.imu.module_clock.ppm, -12.5);
  EXPECT_EQ(b.get("mag.delay_s"), "0.025");
  EXPECT_THROW(b.set("mag.delay_ms", "10"), std::invalid_argument);
}

TEST(SimRun, InvalidRecordLengthThrows) {
  SimConfig cfg = make_sim_config();
  cfg.record_s = 0.0;
  const ScriptedProfile p({ProfilePhase::rest(1.0)});
  EXPECT_THROW(simulate_run(cfg, p, 1), std::invalid_argument);
}

// Golden file: 20 s (5 s rest, then 90 °/s), seed 1, `paper` profile, register samples bit
// for bit. IMURIG_UPDATE_GOLDEN=1 rewrites the file instead of comparing.
TEST(SimRun, GoldenPaperSeed1) {
  SimConfig cfg = make_sim_config(SimProfile::kPaper);
  cfg.record_s = 20.0;
  const ScriptedProfile p({ProfilePhase::rest(5.0), ProfilePhase::rotate_for(kPi / 2, 15.0)},
                          kTableAccel);
  const SimulatedRun run = simulate_run(cfg, p, 1);
  const std::string text = register_csv(run.registers);
  const std::filesystem::path path =
      std::filesystem::path(IMURIG_TEST_DATA_DIR) / "golden" / "sim_paper_seed1.csv";
  const char* update = std::getenv("IMURIG_UPDATE_GOLDEN");
  if (update != nullptr && std::string(update) == "1") {
    std::filesystem::create_directories(path.parent_path());
    std::ofstream(path, std::ios::binary) << text;
    GTEST_SKIP() << "golden file rewritten: " << path;
  }
  std::ifstream in(path, std::ios::binary);
  ASSERT_TRUE(in.good()) << "missing " << path << " (run with IMURIG_UPDATE_GOLDEN=1)";
  std::stringstream golden;
  golden << in.rdbuf();
  const std::string expected = golden.str();
  ASSERT_EQ(text.size(), expected.size());
  if (text != expected) {
    std::size_t line = 1, i = 0;
    while (i < text.size() && text[i] == expected[i]) line += text[i++] == '\n';
    FAIL() << "register samples differ from " << path << " at line " << line;
  }
  EXPECT_LT(text.size(), 300'000u);
}

}  // namespace
}  // namespace imurig::sim
