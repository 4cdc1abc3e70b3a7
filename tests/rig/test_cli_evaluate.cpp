// `rig evaluate` end to end: a pair with a known constant error (heading 7°, inclination 3°, so
// total 2·acos(cos 3.5° · cos 1.5°)), one file and a directory of pairs, and its errors.
#include <gtest/gtest.h>

#include <cmath>
#include <filesystem>
#include <fstream>

#include <nlohmann/json.hpp>

#include "estimators/types.hpp"
#include "tests/support/rig_cli.hpp"

namespace imurig {
namespace {

namespace fs = std::filesystem;
using ::imurig::test::run_rig;

void write_pair(const fs::path& estimate, const fs::path& truth) {
  const Quat e = Quat(Eigen::AngleAxisd(7.0 * kDegToRad, Vec3::UnitZ())) *
                 Quat(Eigen::AngleAxisd(3.0 * kDegToRad, Vec3::UnitX()));
  std::ofstream est(estimate);
  std::ofstream tru(truth);
  est.precision(17);
  tru.precision(17);
  est << "t_s,qw,qx,qy,qz,bx,by,bz\n";
  tru << "t_s,qw,qx,qy,qz,moving\n";
  for (int i = 0; i < 100; ++i) {
    const double t = 0.01 * i;
    const Quat q(Eigen::AngleAxisd(0.7 * t, Vec3(0.2, 1.0, -0.4).normalized()));
    const Quat qe = e * q;
    est << t << "," << qe.w() << "," << qe.x() << "," << qe.y() << "," << qe.z() << ",0,0,0\n";
    if (i == 50) {
      tru << t << ",nan,nan,nan,nan,1\n";
    } else {
      tru << t << "," << q.w() << "," << q.x() << "," << q.y() << "," << q.z() << ","
          << (i >= 10 ? 1 : 0) << "\n";
    }
  }
}

TEST(CliEvaluate, KnownConstantErrorOnePairAndADirectory) {
  const fs::path dir = test::scratch_dir("rig_cli_evaluate");
  write_pair(dir / "a.csv", dir / "a_truth.csv");
  write_pair(dir / "b.csv", dir / "b_truth.csv");
  const double total =
      2.0 * std::acos(std::cos(3.5 * kDegToRad) * std::cos(1.5 * kDegToRad)) * kRadToDeg;

  test::RigResult r = run_rig("evaluate --estimate " + (dir / "a.csv").string() + " --truth " +
                              (dir / "a_truth.csv").string() + " --format json");
  ASSERT_EQ(r.exit_code, 0) << r.output;
  nlohmann::json j = nlohmann::json::parse(r.out);
  ASSERT_EQ(j.size(), 1u);
  EXPECT_NEAR(j[0]["heading_deg"].get<double>(), 7.0, 1e-6);
  EXPECT_NEAR(j[0]["inclination_deg"].get<double>(), 3.0, 1e-6);
  EXPECT_NEAR(j[0]["total_deg"].get<double>(), total, 1e-6);
  EXPECT_EQ(j[0]["scored"].get<int>(), 89);  // 90 moving, one occluded

  r = run_rig("evaluate --dir " + dir.string() + " --format json --samples all");
  ASSERT_EQ(r.exit_code, 0) << r.output;
  j = nlohmann::json::parse(r.out);
  ASSERT_EQ(j.size(), 3u);
  EXPECT_EQ(j[2]["trial"], "mean");
  EXPECT_EQ(j[0]["scored"].get<int>(), 99);
  EXPECT_NEAR(j[2]["total_deg"].get<double>(), total, 1e-6);

  r = run_rig("evaluate --estimate " + (dir / "a.csv").string() + " --truth " +
              (dir / "nope.csv").string());
  EXPECT_NE(r.exit_code, 0);
  EXPECT_NE(r.output.find("nope.csv"), std::string::npos) << r.output;
  fs::remove_all(dir);
}

}  // namespace
}  // namespace imurig
