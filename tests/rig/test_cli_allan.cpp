// `rig simulate static` and `rig allan` end to end through the built binary: the files of --out,
// the closed loop (identified noise back into the simulator) and clear errors for bad records.
#include <gtest/gtest.h>

#include <sys/wait.h>
#include <unistd.h>

#include <algorithm>
#include <cmath>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <sstream>
#include <string>

#include "estimators/noise_model.hpp"
#include "estimators/sensor_noise.hpp"
#include "rig/io/noise_model_io.hpp"
#include "tests/support/rig_cli.hpp"

namespace imurig {
namespace {

using ::imurig::test::RigResult;
using ::imurig::test::run_rig;
using ::imurig::test::slurp;

namespace fs = std::filesystem;
using est::NoiseTerm;

std::string read_text(const fs::path& path) {
  std::ifstream in(path);
  std::stringstream text;
  text << in.rdbuf();
  return text.str();
}

class CliAllan : public ::testing::Test {
 protected:
  static void SetUpTestSuite() {
    dir_ = fs::temp_directory_path() / ("rig_cli_allan_" + std::to_string(::getpid()));
    fs::remove_all(dir_);
    fs::create_directories(dir_);
  }
  static void TearDownTestSuite() { fs::remove_all(dir_); }
  static fs::path dir_;
};
fs::path CliAllan::dir_;

// Gyro white noise as the analysis sees it: the density plus register rounding.
double measured_gyro_n(int axis) {
  return std::sqrt(std::pow(paper_noise().gyro_white[axis], 2) +
                   kGyroLsbRadS * kGyroLsbRadS * kImuSamplePeriodS / 12.0);
}

TEST_F(CliAllan, SimulateStaticThenAllanWritesEveryFile) {
  const fs::path csv = dir_ / "static.csv";
  const RigResult sim = run_rig("simulate static --hours 0.5 --seed 3 --out " + csv.string());
  ASSERT_EQ(sim.exit_code, 0) << sim.output;
  EXPECT_NE(sim.output.find("180000 gyro"), std::string::npos) << sim.output;
  ASSERT_GT(fs::file_size(csv), 1'000'000u);

  const fs::path out = dir_ / "allan";
  const RigResult allan = run_rig("allan --input " + csv.string() + " --out " + out.string());
  ASSERT_EQ(allan.exit_code, 0) << allan.output;
  // The table in the paper's layout, in conventional units.
  EXPECT_NE(allan.output.find("deg/sqrt(h)"), std::string::npos) << allan.output;
  EXPECT_NE(allan.output.find("m/s/sqrt(h)"), std::string::npos) << allan.output;
  EXPECT_NE(allan.output.find("gz"), std::string::npos);

  for (const char* name : {"imu.yaml", "noise.json", "allan_gyro.csv", "allan_acc.csv",
                           "allan_gyro.png", "allan_gyro.svg", "allan_acc.png", "allan_acc.svg"}) {
    ASSERT_TRUE(fs::exists(out / name)) << name;
    EXPECT_GT(fs::file_size(out / name), 300u) << name;
  }
  const std::string curves = read_text(out / "allan_gyro.csv");
  EXPECT_EQ(curves.substr(0, curves.find('\n')),
            "tau_s,gx,gy,gz,gx_lower,gx_upper,gy_lower,gy_upper,gz_lower,gz_upper");
  EXPECT_GT(std::count(curves.begin(), curves.end(), '\n'), 40);
  EXPECT_EQ(read_text(out / "allan_acc.csv").substr(0, 14), "tau_s,ax,ay,az");

  // The files carry the simulated noise: N of every axis within 3 % (30 min of data).
  const est::NoiseModel json = io::read_noise_model(out / "noise.json");
  const est::NoiseModel yaml = io::read_noise_model(out / "imu.yaml");
  EXPECT_DOUBLE_EQ(json.update_rate_hz, 100.0);
  for (int a = 0; a < 3; ++a) {
    const double n = json.gyro.axes[static_cast<std::size_t>(a)].value(NoiseTerm::kRandomWalk);
    EXPECT_NEAR(n / measured_gyro_n(a), 1.0, 0.03) << a;
  }
  EXPECT_DOUBLE_EQ(yaml.gyro.axes[0].value(NoiseTerm::kRandomWalk),
                   json.gyro.values(NoiseTerm::kRandomWalk).maxCoeff());

  // Closed loop: the identified model drives the simulator, whose record gives it back.
  const fs::path csv2 = dir_ / "static2.csv";
  const RigResult sim2 = run_rig("simulate static --hours 0.5 --seed 4 --no-mag --noise " +
                                 (out / "noise.json").string() + " --out " + csv2.string());
  ASSERT_EQ(sim2.exit_code, 0) << sim2.output;
  const fs::path out2 = dir_ / "allan2";
  const RigResult allan2 = run_rig("allan --input " + csv2.string() + " --out " + out2.string() +
                                   " --no-plots --format json");
  ASSERT_EQ(allan2.exit_code, 0) << allan2.output;
  EXPECT_EQ(allan2.output.front(), '[');
  const est::NoiseModel again = io::read_noise_model(out2 / "noise.json");
  for (std::size_t a = 0; a < 3; ++a) {
    EXPECT_NEAR(again.gyro.axes[a].value(NoiseTerm::kRandomWalk) /
                    json.gyro.axes[a].value(NoiseTerm::kRandomWalk),
                1.0, 0.04)
        << a;
    EXPECT_NEAR(again.acc.axes[a].value(NoiseTerm::kRandomWalk) /
                    json.acc.axes[a].value(NoiseTerm::kRandomWalk),
                1.0, 0.04)
        << a;
  }
  EXPECT_FALSE(fs::exists(out2 / "allan_gyro.png"));

  // The estimator takes the model too.
  const RigResult est =
      run_rig("estimate --input " + csv.string() + " --estimator eskf --init paper --noise " +
              (out / "imu.yaml").string() + " --output " + (dir_ / "est.csv").string());
  ASSERT_EQ(est.exit_code, 0) << est.output;
  EXPECT_NE(est.output.find("gyro_noise="), std::string::npos) << est.output;
}

TEST_F(CliAllan, GyroOnlyAndOptions) {
  const fs::path csv = dir_ / "short.csv";
  ASSERT_EQ(run_rig("simulate static --hours 0.05 --no-mag --out " + csv.string()).exit_code, 0);
  const RigResult r = run_rig("allan --input " + csv.string() +
                              " --axes gyro --octave --window N=0.05:5 --format csv");
  ASSERT_EQ(r.exit_code, 0) << r.output;
  EXPECT_EQ(r.output.substr(0, 18), "sensor,axis,term,s");
  EXPECT_EQ(r.output.find("acc,"), std::string::npos);
  const RigResult bad_window = run_rig("allan --input " + csv.string() + " --window X=1:2");
  EXPECT_NE(bad_window.exit_code, 0);
  EXPECT_NE(bad_window.output.find("unknown term 'X'"), std::string::npos) << bad_window.output;
}

TEST_F(CliAllan, BadRecordsGiveClearErrors) {
  const auto write = [&](const std::string& name, const std::string& text) {
    const fs::path p = dir_ / name;
    std::ofstream(p) << text;
    return p.string();
  };
  const RigResult empty = run_rig("allan --input " + write("empty.csv", ""));
  EXPECT_NE(empty.exit_code, 0);
  EXPECT_NE(empty.output.find("empty file"), std::string::npos) << empty.output;

  std::string constant = "t_s,gx,gy,gz,ax,ay,az,mx,my,mz\n";
  std::string nan_rows = constant;
  std::string short_rows = constant;
  for (int i = 0; i < 2000; ++i) {
    const std::string v = std::to_string(0.001 * ((i * 7919) % 13) - 0.006);
    constant += std::to_string(i * 0.01) + ",0," + v + "," + v + "," + v + "," + v + ",9.81,,,\n";
    nan_rows += std::to_string(i * 0.01) + "," + (i == 500 ? "nan" : v) + "," + v + "," + v + "," +
                v + "," + v + ",9.8,,,\n";
    if (i < 50) short_rows += std::to_string(i * 0.01) + "," + v + "," + v + "," + v + ",,,,,,\n";
  }
  const RigResult flat = run_rig("allan --input " + write("constant.csv", constant));
  EXPECT_NE(flat.exit_code, 0);
  EXPECT_NE(flat.output.find("column gx is constant"), std::string::npos) << flat.output;
  const RigResult nan = run_rig("allan --input " + write("nan.csv", nan_rows));
  EXPECT_NE(nan.exit_code, 0);
  EXPECT_NE(nan.output.find("not finite"), std::string::npos) << nan.output;
  const RigResult too_short =
      run_rig("allan --axes gyro --input " + write("short.csv", short_rows));
  EXPECT_NE(too_short.exit_code, 0);
  EXPECT_NE(too_short.output.find("too short"), std::string::npos) << too_short.output;
  const RigResult no_acc = run_rig("allan --input " + write("short2.csv", short_rows));
  EXPECT_NE(no_acc.exit_code, 0);
  EXPECT_NE(no_acc.output.find("accelerometer"), std::string::npos) << no_acc.output;
}

}  // namespace
}  // namespace imurig
