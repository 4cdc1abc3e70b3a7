// `rig estimate` end to end through the built binary: recordings from elsewhere at other rates,
// with jitter, gaps and without a magnetometer, and a clear error for a bad row.
#include <gtest/gtest.h>

#include <sys/wait.h>
#include <unistd.h>

#include <algorithm>
#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <sstream>
#include <string>

#include "estimators/quaternion.hpp"
#include "rig/io/float_format.hpp"
#include "rig/io/recording_csv.hpp"
#include "rig/sim/normal.hpp"
#include "rig/sim/sim_profiles.hpp"
#include "rig/sim/simulated_run.hpp"
#include "tests/support/rig_cli.hpp"

namespace imurig {
namespace {

using ::imurig::test::RigResult;
using ::imurig::test::run_rig;
using ::imurig::test::slurp;

namespace fs = std::filesystem;

// A 60 s rest + 90 °/s recording from the simulator, rewritten at `rate_hz` with timing jitter
// and a gap, optionally without the magnetometer: the kind of file a user brings.
// The run's world refers to the profile, so both live for the whole test program.
const sim::SimulatedRun& base_run() {
  static const sim::SimConfig config = [] {
    sim::SimConfig c = sim::make_sim_config(sim::SimProfile::kPaper);
    c.record_s = 120.0;
    c.world.radius_m = 0.0;  // on the axis: no centripetal tilt, the filters' model holds exactly
    return c;
  }();
  static const sim::ScriptedProfile profile(
      {sim::ProfilePhase::rest(60.0), sim::ProfilePhase::revolutions_at(kPi / 2, 10.0)},
      config.table_accel_rad_s2);
  static const sim::SimulatedRun run = sim::simulate_run(config, profile, 8);
  return run;
}

ImuRecording resample(const sim::SimulatedRun& run, double rate_hz, bool with_mag,
                      std::uint64_t seed) {
  // Truth-based samples (noise-free but for rounding) at the new rate: this test is about the
  // file path and the timing, not the noise model.
  sim::NormalGenerator g(seed);
  ImuRecording rec;
  const double period = 1.0 / rate_hz;
  for (double t = 0.0; t < 118.0; t += period) {
    if (t > 80.0 && t < 80.5) continue;  // a gap of half a second
    const double jitter = (g.uniform() - 0.5) * 0.2 * period;
    const double ts = t + jitter;
    const sim::WorldState w = run.truth_at_world(ts);
    const std::int64_t t_ns = s_to_ns(ts);
    rec.gyr.push_back({t_ns, w.omega_b});
    rec.acc.push_back({t_ns, w.specific_force_b});
    if (with_mag && static_cast<long>(t * 40.0) != static_cast<long>((t - period) * 40.0)) {
      rec.mag.push_back({t_ns, w.field_b_uT});
    }
  }
  return rec;
}

// Largest attitude error of the estimate file against the world truth, after the first 5 s.
double worst_error_deg(const fs::path& estimates, const sim::SimulatedRun& run, bool yaw_free) {
  std::ifstream in(estimates);
  std::string line;
  std::getline(in, line);
  double worst = 0.0;
  while (std::getline(in, line)) {
    double v[8];
    std::istringstream fields(line);
    for (double& x : v) {
      std::string f;
      std::getline(fields, f, ',');
      x = std::stod(f);
    }
    if (v[0] < 5.0) continue;
    const Quat q_est(v[1], v[2], v[3], v[4]);
    const Quat q_true = run.truth_at_world(v[0]).q_wb;
    double err;
    if (yaw_free) {  // without a magnetometer only the tilt is observable
      err = std::acos(std::clamp((q_est * Vec3::UnitZ()).dot(q_true * Vec3::UnitZ()), -1.0, 1.0));
    } else {
      err = attitude_angle(q_est, q_true);
    }
    worst = std::max(worst, err * kRadToDeg);
  }
  return worst;
}

TEST(CliEstimate, JitteredRecordingWithoutMagnetometerAt200Hz) {
  const sim::SimulatedRun& run = base_run();
  const fs::path dir = ::imurig::test::scratch_dir("rig_cli_estimate");
  io::write_recording_csv(dir / "rec200.csv", resample(run, 200.0, false, 1));
  for (const char* estimator : {"pcf", "eskf-adaptive"}) {
    const RigResult r =
        run_rig("estimate --input " + (dir / "rec200.csv").string() + " --estimator " + estimator +
                " --output " + (dir / "q.csv").string());
    ASSERT_EQ(r.exit_code, 0) << r.output;
    EXPECT_NE(r.output.find("mag_samples"), std::string::npos) << r.output;
    EXPECT_LT(worst_error_deg(dir / "q.csv", run, true), 1.0) << estimator;
  }
  fs::remove_all(dir);
}

TEST(CliEstimate, RecordingAt1000HzWithMagnetometerGivenB0) {
  const sim::SimulatedRun& run = base_run();
  const fs::path dir = ::imurig::test::scratch_dir("rig_cli_estimate");
  io::write_recording_csv(dir / "rec1k.csv", resample(run, 1000.0, true, 2));
  const RigResult r = run_rig("estimate --input " + (dir / "rec1k.csv").string() +
                              " --estimator eskf --b0 5,8,18.5 --output " +
                              (dir / "q.csv").string() + " --format json");
  ASSERT_EQ(r.exit_code, 0) << r.output;
  EXPECT_NE(r.output.find("\"field\""), std::string::npos) << r.output;
  EXPECT_LT(worst_error_deg(dir / "q.csv", run, false), 1.0);
  fs::remove_all(dir);
}

TEST(CliEstimate, BadRowIsNamedByLine) {
  const fs::path dir = ::imurig::test::scratch_dir("rig_cli_estimate");
  std::ofstream(dir / "bad.csv") << "t_s,gx,gy,gz,ax,ay,az,mx,my,mz\n"
                                 << "0.00,0,0,0,0,0,9.81,,,\n"
                                 << "0.01,0,0,0,0,abc,9.81,,,\n";
  const RigResult r = run_rig("estimate --input " + (dir / "bad.csv").string() +
                              " --estimator pcf --output " + (dir / "q.csv").string());
  EXPECT_NE(r.exit_code, 0);
  EXPECT_NE(r.output.find("bad.csv:3"), std::string::npos) << r.output;
  EXPECT_NE(r.output.find("ay"), std::string::npos) << r.output;
  EXPECT_FALSE(fs::exists(dir / "q.csv")) << "no output written for a bad input";
  fs::remove_all(dir);
}

TEST(CliEstimate, UnknownParameterListsTheKnownOnes) {
  const sim::SimulatedRun& run = base_run();
  const fs::path dir = ::imurig::test::scratch_dir("rig_cli_estimate");
  io::write_recording_csv(dir / "rec.csv", resample(run, 100.0, true, 3));
  const RigResult r = run_rig("estimate --input " + (dir / "rec.csv").string() +
                              " --estimator pcf --param kq=3 --output " + (dir / "q.csv").string());
  EXPECT_NE(r.exit_code, 0);
  EXPECT_NE(r.output.find("unknown parameter 'kq'"), std::string::npos) << r.output;
  EXPECT_NE(r.output.find("kp"), std::string::npos) << r.output;
  fs::remove_all(dir);
}

// Every output row of an estimate file is finite (no "nan" anywhere).
bool estimates_finite(const fs::path& estimates, std::size_t& rows) {
  std::ifstream in(estimates);
  std::string line;
  std::getline(in, line);
  rows = 0;
  while (std::getline(in, line)) {
    ++rows;
    if (line.find("nan") != std::string::npos || line.find("inf") != std::string::npos) {
      return false;
    }
  }
  return rows > 0;
}

// docs/robustness.md: one gyro value of 1e200 made every row NaN; spikes of 1e3–1e100 gave
// "the recording starts in motion". Now they are rejected, counted and warned about.
TEST(CliEstimate, GyroSpikesAreRejectedWithAWarningAndNeverGiveNaN) {
  const sim::SimulatedRun& run = base_run();
  const fs::path dir = ::imurig::test::scratch_dir("rig_cli_estimate");
  for (const double spike : {1e3, 1e100, 1e200}) {
    ImuRecording rec = resample(run, 100.0, true, 4);
    rec.gyr[2000].v.y() = spike;  // 20 s into the 60 s rest
    io::write_recording_csv(dir / "spike.csv", rec);
    for (const char* estimator : {"dcf", "eskf"}) {
      const RigResult r =
          run_rig("estimate --input " + (dir / "spike.csv").string() + " --estimator " + estimator +
                  " --b0 5,8,18.5 --output " + (dir / "q.csv").string());
      ASSERT_EQ(r.exit_code, 0) << spike << " " << estimator << ": " << r.output;
      EXPECT_NE(r.output.find("warning: "), std::string::npos) << r.output;
      EXPECT_NE(r.output.find("1 implausible gyro samples"), std::string::npos) << r.output;
      std::size_t rows = 0;
      EXPECT_TRUE(estimates_finite(dir / "q.csv", rows)) << spike << " " << estimator;
      EXPECT_EQ(rows, rec.gyr.size());
      EXPECT_LT(worst_error_deg(dir / "q.csv", run, false), 2.0) << spike << " " << estimator;
    }
  }
  fs::remove_all(dir);
}

TEST(CliEstimate, ARateBelowTheMinimumIsRefusedClearly) {
  const sim::SimulatedRun& run = base_run();
  const fs::path dir = ::imurig::test::scratch_dir("rig_cli_estimate");
  io::write_recording_csv(dir / "rec1hz.csv", resample(run, 1.0, true, 5));
  const RigResult r = run_rig("estimate --input " + (dir / "rec1hz.csv").string() +
                              " --estimator pcf --output " + (dir / "q.csv").string());
  EXPECT_NE(r.exit_code, 0);
  EXPECT_NE(r.output.find("rec1hz.csv"), std::string::npos) << r.output;
  EXPECT_NE(r.output.find("below the accepted 10 Hz"), std::string::npos) << r.output;
  EXPECT_FALSE(fs::exists(dir / "q.csv"));
  fs::remove_all(dir);
}

TEST(CliEstimate, AHugeGapIsWarnedAboutAndTheFilterReinitialised) {
  const sim::SimulatedRun& run = base_run();
  const fs::path dir = ::imurig::test::scratch_dir("rig_cli_estimate");
  ImuRecording rec = resample(run, 100.0, true, 6);
  const std::int64_t cut = s_to_ns(100.0);
  for (auto* samples : {&rec.gyr, &rec.acc, &rec.mag}) {
    for (TriadSample& s : *samples) {
      if (s.t_ns >= cut) s.t_ns += s_to_ns(1e6);
    }
  }
  io::write_recording_csv(dir / "gap.csv", rec);
  const RigResult r = run_rig("estimate --input " + (dir / "gap.csv").string() +
                              " --estimator eskf --output " + (dir / "q.csv").string());
  ASSERT_EQ(r.exit_code, 0) << r.output;
  EXPECT_NE(r.output.find("1 gaps longer than 1 s"), std::string::npos) << r.output;
  EXPECT_NE(r.output.find("re-initialised"), std::string::npos) << r.output;
  std::size_t rows = 0;
  EXPECT_TRUE(estimates_finite(dir / "q.csv", rows));
  fs::remove_all(dir);
}

}  // namespace
}  // namespace imurig
