// Option ranges (docs/robustness.md, "Limits", cases 41–62): numeric options are range-checked
// while the command line is parsed, before anything runs: a time scale that would spin (inf) or
// take millennia (1e-9), a NaN, a seed that does not fit or is negative, a fault naming a run the
// campaign does not have. Each refusal exits non-zero and names the option and the accepted
// range.
#include <gtest/gtest.h>

#include <string>

#include "tests/robustness/robustness_support.hpp"

namespace imurig::robustness_test {
namespace {

// The run is refused at once; no database, no card.
void expect_refused_run(const std::string& options, const std::string& message) {
  const fs::path dir = scratch_dir("opt");
  const RigResult r = run_rig(
      "run smoke --sim --quiet --db " + (dir / "x.db").string() + " " + options, "timeout 60");
  EXPECT_NE(r.exit_code, 0) << options << ": " << r.out << r.err;
  EXPECT_TRUE(contains(r.out + r.err, message)) << options << ": " << r.out << r.err;
  EXPECT_FALSE(fs::exists(dir / "x.db")) << options;
  EXPECT_FALSE(fs::exists(dir / "x.db.sim-sd")) << options;
}

TEST(OptionRanges, TimeScaleOutsideTheRangeIsRefusedWithTheRange) {
  for (const char* bad : {"inf", "-inf", "nan", "-1", "1e-9", "0.05", "1e6"}) {
    expect_refused_run(std::string("--time-scale ") + bad,
                       std::string("'") + bad +
                           "' is not a time scale: 0 (virtual time) or a finite number from 0.1 "
                           "to 1000");
  }
}

TEST(OptionRanges, RigSimTimeScaleToo) {
  for (const char* bad : {"inf", "0", "nan", "1e-9"}) {
    const RigResult r = run_rig(std::string("sim --duration 1 --time-scale ") + bad, "timeout 60");
    EXPECT_NE(r.exit_code, 0) << bad << r.out << r.err;
    EXPECT_TRUE(contains(r.out + r.err, "--time-scale")) << bad << r.out << r.err;
  }
}

TEST(OptionRanges, SeedsThatDoNotFitOrAreNegativeAreRefused) {
  for (const char* bad : {"99999999999999999999999", "-5", "9223372036854775808", "1.5", "x"}) {
    expect_refused_run(
        std::string("--seed ") + bad,
        std::string("'") + bad + "' is not a seed: an integer from 0 to 9223372036854775807");
  }
  const RigResult r = run_rig("sim --duration 1 --seed -5", "timeout 60");
  EXPECT_NE(r.exit_code, 0) << r.out << r.err;
  EXPECT_TRUE(contains(r.out + r.err, "is not a seed")) << r.out << r.err;
}

TEST(OptionRanges, AFaultNamingARunTheCampaignDoesNotHaveIsRefused) {
  expect_refused_run("--faults stall:9", "--faults stall:9: names run 9, but campaign ");
  expect_refused_run("--faults stall:9", "smoke.toml has 1 run (1 to 1)");
  const fs::path dir = scratch_dir("faults_table4");
  const RigResult r = run_rig("run table4 --sim --quiet --faults link-loss:2,stall:9 --db " +
                              (dir / "x.db").string());
  EXPECT_EQ(r.exit_code, 2) << r.out << r.err;  // a usage error: nothing ran
  EXPECT_TRUE(contains(r.err, "names run 9, but campaign")) << r.err;
  EXPECT_TRUE(contains(r.err, "has 5 runs (1 to 5)")) << r.err;
}

TEST(OptionRanges, OtherNumericOptionsOfRunAreChecked) {
  expect_refused_run("--clock-ppm nan", "'nan' is not a number from -10000 to 10000");
  expect_refused_run("--threads -1", "'-1' is not an integer from 0 to 1024");
}

TEST(OptionRanges, ImportRateIsChecked) {
  const fs::path dir = scratch_dir("import_rate");
  const RigResult r = run_rig("import " + corpus("good.csv").string() + " --rate nan --db " +
                              (dir / "x.db").string());
  EXPECT_NE(r.exit_code, 0) << r.out << r.err;
  EXPECT_TRUE(contains(r.out + r.err, "'nan' is not a number from 0 to 10000")) << r.out << r.err;
  EXPECT_FALSE(fs::exists(dir / "x.db"));
}

// Exit status (docs/cli.md): a command line refused by CLI11 and one refused by the command
// itself are both 2; a file that cannot be used is 3.
TEST(OptionRanges, RefusedCommandLinesExitTwoAndFailedWorkExitsThree) {
  const RigResult by_cli11 = run_rig("import " + corpus("good.csv").string() + " --rate nan");
  EXPECT_EQ(by_cli11.exit_code, 2) << by_cli11.out << by_cli11.err;
  const RigResult by_command = run_rig("estimate --input " + corpus("good.csv").string() +
                                       " --estimator rcf --output /dev/null --param tau_acc");
  EXPECT_EQ(by_command.exit_code, 2) << by_command.out << by_command.err;
  EXPECT_TRUE(contains(by_command.err, "--param 'tau_acc': expected key=value")) << by_command.err;
  const RigResult failed = run_rig(
      "estimate --input /nonexistent/r.csv --estimator rcf --output "
      "/dev/null");
  EXPECT_EQ(failed.exit_code, 3) << failed.out << failed.err;
  EXPECT_TRUE(contains(failed.err, "/nonexistent/r.csv")) << failed.err;
}

// A filter the results layer refuses is a usage error too, found before the database is opened:
// the missing database is not what the user hears about.
TEST(OptionRanges, RefusedQueryFiltersExitTwoBeforeTheDatabaseIsOpened) {
  const std::string db = (scratch_dir("query") / "missing.db").string();
  const RigResult date = run_rig("query runs --db " + db + " --since 2026-02-31");
  EXPECT_EQ(date.exit_code, 2) << date.out << date.err;
  EXPECT_TRUE(contains(date.err, "--since '2026-02-31': 2026-02 has no day 31")) << date.err;
  const RigResult rate = run_rig("query results --db " + db + " --rate 90:18");
  EXPECT_EQ(rate.exit_code, 2) << rate.out << rate.err;
  EXPECT_TRUE(contains(rate.err, "--rate '90:18'")) << rate.err;
  const RigResult estimator = run_rig("compare --db " + db + " --estimator kalman");
  EXPECT_EQ(estimator.exit_code, 2) << estimator.out << estimator.err;
  EXPECT_TRUE(contains(estimator.err, "--estimator 'kalman': unknown estimator")) << estimator.err;
  const RigResult missing = run_rig("query runs --db " + db + " --since 2026-02-28");
  EXPECT_EQ(missing.exit_code, 3) << missing.out << missing.err;
  EXPECT_TRUE(contains(missing.err, db)) << missing.err;
}

}  // namespace
}  // namespace imurig::robustness_test
