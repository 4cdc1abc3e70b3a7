// `rig calibrate mag|bias` end to end through the built binary, on recording CSVs written from
// the simulator (and one from `rig simulate static`): results, the JSON and the Fig. 4 plot in
// --out, and a clear error with a non-zero exit for data that cannot be calibrated.
#include <gtest/gtest.h>

#include <sys/wait.h>
#include <unistd.h>

#include <cmath>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <sstream>
#include <string>
#include <vector>

#include <nlohmann/json.hpp>

#include "rig/io/recording_csv.hpp"
#include "rig/sim/sim_profiles.hpp"
#include "rig/sim/simulated_run.hpp"
#include "tests/support/rig_cli.hpp"

namespace imurig {
namespace {

using ::imurig::test::RigResult;
using ::imurig::test::run_rig;
using ::imurig::test::slurp;

namespace fs = std::filesystem;

const Vec3 kHardIron(12.0, -7.0, 20.0);

// Rest, `revolutions` at `rate_dps`, rest: the paper's profile with the realistic hard iron,
// mounted chip up or (flipped) chip down.
fs::path write_rotation(const std::string& name, double rate_dps, double revolutions, bool flipped,
                        std::uint64_t seed) {
  sim::SimConfig c = sim::make_sim_config(sim::SimProfile::kPaper);
  c.imu.mag.hard_iron_uT = kHardIron;
  if (flipped) c.world.q_table_sensor = Quat::Identity();
  const sim::ProfilePhase turn =
      sim::ProfilePhase::revolutions_at(rate_dps * kDegToRad, revolutions);
  c.record_s = 10.0 + sim::ScriptedProfile::phase_duration_s(turn, c.table_accel_rad_s2);
  const sim::ScriptedProfile profile(
      {sim::ProfilePhase::rest(5.0), turn, sim::ProfilePhase::rest(5.0)}, c.table_accel_rad_s2);
  const sim::SimulatedRun run = sim::simulate_run(c, profile, seed);
  const fs::path path = ::imurig::test::scratch_dir("rig_cli_calibrate") / name;
  io::write_recording_csv(path, run.recording);
  return path;
}

TEST(CliCalibrate, MagCircleWritesResultAndFigureFour) {
  const fs::path csv = write_rotation("rot.csv", 90.0, 20.0, false, 1);
  const fs::path out = ::imurig::test::scratch_dir("rig_cli_calibrate") / "mag_out";
  const RigResult r = run_rig("calibrate mag --input " + csv.string() + " --out " + out.string() +
                              " --expected-horizontal-ut 9.43 --format json");
  ASSERT_EQ(r.exit_code, 0) << r.out << r.err;
  const nlohmann::json j = nlohmann::json::parse(r.out);
  EXPECT_EQ(j["status"], "ok");
  EXPECT_EQ(j["model"], "circle");
  EXPECT_NEAR(j["hard_iron_uT"][0].get<double>(), kHardIron.x(), 0.05);
  EXPECT_NEAR(j["hard_iron_uT"][1].get<double>(), kHardIron.y(), 0.05);
  EXPECT_FALSE(j["z_determined"].get<bool>());
  EXPECT_NEAR(j["radius_uT"].get<double>(), std::hypot(5.0, 8.0), 0.05);
  EXPECT_NEAR(j["quality"]["arc_deg"].get<double>(), 360.0, 1.0);
  EXPECT_TRUE(j["quality"]["converged"].get<bool>());
  // Only the rotation was fitted (20 turns at 90 °/s = 80 s of 40 Hz samples, plus ramps).
  EXPECT_NEAR(j["quality"]["points"].get<double>(), 3240.0, 120.0);
  // The files: JSON result (same content), the plot as PNG and SVG with its data and script.
  const nlohmann::json file = nlohmann::json::parse(slurp(out / "mag_calibration.json"));
  EXPECT_EQ(file["hard_iron_uT"], j["hard_iron_uT"]);
  const std::string png = slurp(out / "mag_xy.png");
  ASSERT_GT(png.size(), 1000u);
  EXPECT_EQ(png.substr(1, 3), "PNG");
  const std::string svg = slurp(out / "mag_xy.svg");
  EXPECT_NE(svg.find("<svg"), std::string::npos);
  EXPECT_TRUE(fs::exists(out / "mag_xy.gp"));
  EXPECT_TRUE(fs::exists(out / "mag_xy.dat"));
  // The table form names the result too.
  const RigResult t = run_rig("calibrate mag --input " + csv.string());
  ASSERT_EQ(t.exit_code, 0) << t.err;
  EXPECT_NE(t.out.find("hard_iron_uT"), std::string::npos);
  EXPECT_NE(t.out.find("z not determined"), std::string::npos);
}

TEST(CliCalibrate, MagFlippedPairGivesTheZOffsetAndCalibratedRecording) {
  const fs::path up = write_rotation("up.csv", 90.0, 10.0, false, 2);
  const fs::path down = write_rotation("down.csv", 90.0, 10.0, true, 3);
  const fs::path calibrated = ::imurig::test::scratch_dir("rig_cli_calibrate") / "calibrated.csv";
  const RigResult r =
      run_rig("calibrate mag --input " + up.string() + " --flipped " + down.string() +
              " --format json --write-calibrated " + calibrated.string());
  ASSERT_EQ(r.exit_code, 0) << r.out << r.err;
  const nlohmann::json j = nlohmann::json::parse(r.out);
  EXPECT_TRUE(j["z_determined"].get<bool>());
  for (int k = 0; k < 3; ++k) EXPECT_NEAR(j["hard_iron_uT"][k].get<double>(), kHardIron(k), 0.05);
  EXPECT_NEAR(j["z_pair"]["half_difference_uT"].get<double>(), 18.5, 0.1);
  // The calibrated recording: the rotation's x-y circle is centred on the origin, z reads the
  // vertical field (−18.5 µT chip up).
  const ImuRecording rec = io::read_recording_csv(calibrated);
  Vec3 mean = Vec3::Zero();
  for (const TriadSample& s : rec.mag) mean += s.v;
  mean /= static_cast<double>(rec.mag.size());
  EXPECT_NEAR(mean.z(), -18.5, 0.05);
  // The pair given the wrong way round (both chip up) is refused by the accelerometer check.
  const RigResult same =
      run_rig("calibrate mag --input " + up.string() + " --flipped " + up.string());
  EXPECT_NE(same.exit_code, 0);
  EXPECT_NE(same.err.find("not_flipped"), std::string::npos) << same.err;
}

TEST(CliCalibrate, MagRefusalsFailWithTheirReason) {
  // A 20° arc.
  const fs::path arc = write_rotation("arc.csv", 10.0, 20.0 / 360.0, false, 4);
  const fs::path out = ::imurig::test::scratch_dir("rig_cli_calibrate") / "arc_out";
  const RigResult r = run_rig("calibrate mag --input " + arc.string() + " --out " + out.string());
  EXPECT_EQ(r.exit_code, 3);
  EXPECT_NE(r.err.find("short_arc"), std::string::npos) << r.err;
  EXPECT_NE(r.err.find("covered arc"), std::string::npos) << r.err;
  EXPECT_NE(r.out.find("status"), std::string::npos);  // metrics still printed
  // The refusal is recorded in the JSON; no plot is drawn.
  EXPECT_EQ(nlohmann::json::parse(slurp(out / "mag_calibration.json"))["status"], "short_arc");
  EXPECT_FALSE(fs::exists(out / "mag_xy.png"));
  // The 3-D fit on one rotation: planar.
  const fs::path rot = write_rotation("rot3.csv", 90.0, 5.0, false, 5);
  const RigResult p = run_rig("calibrate mag --fit ellipsoid --input " + rot.string());
  EXPECT_EQ(p.exit_code, 3);
  EXPECT_NE(p.err.find("planar"), std::string::npos) << p.err;
  // A radius far from the expected field.
  const RigResult m =
      run_rig("calibrate mag --input " + rot.string() + " --expected-horizontal-ut 30");
  EXPECT_EQ(m.exit_code, 3);
  EXPECT_NE(m.err.find("radius_mismatch"), std::string::npos) << m.err;
  // Static data: no rotation to fit.
  const fs::path still = write_rotation("still.csv", 90.0, 0.0001, false, 6);
  const RigResult s = run_rig("calibrate mag --input " + still.string());
  EXPECT_NE(s.exit_code, 0);
  EXPECT_NE(s.err.find("no rotation found"), std::string::npos) << s.err;
}

TEST(CliCalibrate, BadFilesGiveClearErrors) {
  const fs::path dir = ::imurig::test::scratch_dir("rig_cli_calibrate");
  const auto expect_error = [](const std::string& args, const std::string& text) {
    const RigResult r = run_rig(args);
    EXPECT_NE(r.exit_code, 0) << args;
    EXPECT_NE(r.err.find(text), std::string::npos) << args << "\n" << r.err;
  };
  // Empty file, header only, missing file.
  std::ofstream(dir / "empty.csv").close();
  expect_error("calibrate mag --input " + (dir / "empty.csv").string(), "empty.csv");
  expect_error("calibrate bias --input " + (dir / "empty.csv").string(), "empty.csv");
  std::ofstream(dir / "header.csv") << "t_s,gx,gy,gz,ax,ay,az,mx,my,mz\n";
  expect_error("calibrate mag --input " + (dir / "header.csv").string(), "header.csv");
  expect_error("calibrate mag --input " + (dir / "missing.csv").string(), "missing.csv");
  // NaN in a field: the reader names file, line and column.
  {
    std::ofstream f(dir / "nan.csv");
    f << "t_s,gx,gy,gz,ax,ay,az,mx,my,mz\n0,0,0,0,0,0,9.81,1,2,3\n0.01,0,0,0,0,0,9.81,nan,2,3\n";
  }
  expect_error("calibrate mag --input " + (dir / "nan.csv").string(), "nan.csv:3");
  // Constant magnetometer columns (a stuck chip), with a turning gyro; and too short a record.
  {
    std::ofstream f(dir / "constant.csv");
    std::ofstream g(dir / "short.csv");
    f << "t_s,gx,gy,gz,ax,ay,az,mx,my,mz\n";
    g << "t_s,gx,gy,gz,ax,ay,az,mx,my,mz\n";
    for (int i = 0; i < 2000; ++i) {
      const double a = 0.01 * i;
      f << 0.01 * i << ",0,0,-1.57,0,0,9.81,5," << std::cos(a) << ",-18\n";
      if (i < 500) g << 0.01 * i << ",0.001,0.002,-0.001,0.01,0.02,9.8" << (i % 7) << ",,,\n";
    }
  }
  expect_error("calibrate mag --samples all --input " + (dir / "constant.csv").string(),
               "constant_data");
  expect_error("calibrate bias --input " + (dir / "short.csv").string(), "too_short");
  // No magnetometer at all.
  expect_error("calibrate mag --input " + (dir / "short.csv").string(), "no magnetometer samples");
  // Option errors.
  expect_error("calibrate mag --fit sphere --input " + (dir / "short.csv").string(), "--fit");
  expect_error("calibrate mag --fit ellipsoid --expected-horizontal-ut 9 --input " +
                   (dir / "short.csv").string(),
               "--expected-total-ut");
}

TEST(CliCalibrate, BiasFromTheFirstSixtySecondsAndFromRestPhases) {
  // A realistic sensor (drawn turn-on biases) on a level table: 70 s rest, 10 turns, 20 s rest.
  sim::SimConfig c = sim::make_sim_config(sim::SimProfile::kRealistic);
  c.world.q_world_table = Quat::Identity();
  c.record_s = 135.0;
  const sim::ScriptedProfile profile(
      {sim::ProfilePhase::rest(70.0), sim::ProfilePhase::revolutions_at(kPi / 2, 10.0),
       sim::ProfilePhase::rest(20.0)},
      c.table_accel_rad_s2);
  const sim::SimulatedRun run = sim::simulate_run(c, profile, 9);
  const fs::path csv = ::imurig::test::scratch_dir("rig_cli_calibrate") / "bias.csv";
  io::write_recording_csv(csv, run.recording);
  Vec3 truth = Vec3::Zero();
  int n = 0;
  for (const sim::TruthSample& t : run.truth) {
    if (t.t_ns < s_to_ns(60.0)) {
      truth += t.gyro_bias_b;
      ++n;
    }
  }
  truth /= n;
  const fs::path out = ::imurig::test::scratch_dir("rig_cli_calibrate") / "bias_out";
  const RigResult r =
      run_rig("calibrate bias --input " + csv.string() + " --format json --out " + out.string());
  ASSERT_EQ(r.exit_code, 0) << r.out << r.err;
  const nlohmann::json j = nlohmann::json::parse(r.out);
  EXPECT_EQ(j["status"], "ok");
  for (int k = 0; k < 3; ++k) {
    const double sigma = j["gyro_bias_sigma_rad_s"][k].get<double>();
    EXPECT_NEAR(j["gyro_bias_rad_s"][k].get<double>(), truth(k), 4.0 * sigma) << k;
  }
  EXPECT_EQ(j["gyr_samples"], 6000);
  EXPECT_TRUE(j["acc_bias_determined"].get<bool>());
  EXPECT_TRUE(fs::exists(out / "bias_calibration.json"));
  // auto: both rest phases.
  const RigResult a = run_rig("calibrate bias --window auto --format json --input " + csv.string());
  ASSERT_EQ(a.exit_code, 0) << a.err;
  EXPECT_EQ(nlohmann::json::parse(a.out)["intervals"].size(), 2u);
  // A first window that runs into the rotation is refused.
  const RigResult longer = run_rig("calibrate bias --window-s 80 --input " + csv.string());
  EXPECT_EQ(longer.exit_code, 3);
  EXPECT_NE(longer.err.find("not_at_rest"), std::string::npos) << longer.err;
  // Chip up assumed, but told the sensor reads −g on z: mounting mismatch.
  const RigResult mount = run_rig("calibrate bias --acc-rest 0,0,-9.81 --input " + csv.string());
  EXPECT_EQ(mount.exit_code, 3);
  EXPECT_NE(mount.err.find("mounting_mismatch"), std::string::npos) << mount.err;
}

TEST(CliCalibrate, BiasOnARecordFromRigSimulateStatic) {
  const fs::path csv = ::imurig::test::scratch_dir("rig_cli_calibrate") / "static.csv";
  const RigResult s = run_rig("simulate static --hours 0.02 --seed 3 --out " + csv.string());
  ASSERT_EQ(s.exit_code, 0) << s.err;
  const RigResult r = run_rig("calibrate bias --window auto --format json --input " + csv.string());
  ASSERT_EQ(r.exit_code, 0) << r.err;
  const nlohmann::json j = nlohmann::json::parse(r.out);
  // The paper profile has no turn-on bias: the estimate is zero within its noise plus the bias
  // random walk over 72 s (K·√72 ≤ 0.005 °/s·8.5 = 0.04 °/s).
  for (int k = 0; k < 3; ++k) {
    EXPECT_LT(std::abs(j["gyro_bias_dps"][k].get<double>()), 0.1) << k;
  }
  EXPECT_EQ(j["intervals"].size(), 1u);
}

}  // namespace
}  // namespace imurig
