// `rig export` and `rig import` through the built binary: export a run, import its samples and
// truth into a new database with --analyze (the metrics equal the original's, via the metrics
// CSVs), the non-empty --out refusal, a static run's Kalibr YAML, the campaign export, and an
// imported run without truth that `rig analyze` refuses with a clear message.
#include <gtest/gtest.h>

#include <nlohmann/json.hpp>

#include <sys/wait.h>
#include <unistd.h>

#include <cstdlib>
#include <fstream>
#include <string>

#include "db/store.hpp"
#include "rig/analysis/stored_run.hpp"
#include "tests/rig/analysis/stored_run_fixture.hpp"
#include "tests/rig/exchange/exchange_test_support.hpp"
#include "tests/support/rig_cli.hpp"

namespace imurig::exchange {
namespace {

using ::imurig::test::RigResult;
using ::imurig::test::run_rig;
using ::imurig::test::slurp;

using namespace testing;

// metrics.csv without its analysis-id column, so databases with other ids compare.
std::string metrics_without_ids(const std::string& text) {
  std::string out;
  std::size_t pos = 0;
  while (pos < text.size()) {
    const std::size_t nl = text.find('\n', pos);
    const std::string line = text.substr(pos, nl - pos);
    out += line.substr(line.find(',') + 1) + "\n";
    pos = nl + 1;
  }
  return out;
}

TEST(CliExchange, ExportImportAnalyzeReproducesTheMetrics) {
  const fs::path dir = fresh_dir("cli");
  const fs::path db = dir / "rig.db";
  {
    db::Store store(db);
    const db::RunId run = analysis::testing::store_simulated(
                              store, analysis::testing::turning_recording(), "rate-90",
                              db::RunKind::kRotation, 90.0, 2.0, analysis::testing::kTurningRecordS)
                              .run;
    analysis::StoredRunOptions o;
    o.pipeline.threads = 2;
    analysis::analyse_stored_run(store, run, o);
    analysis::testing::store_simulated(store, analysis::testing::static_recording(), "allan",
                                       db::RunKind::kStatic, 0.0, std::nullopt, 60.0);
  }
  const RigResult exported =
      run_rig("export run 1 --db " + db.string() + " --out " + (dir / "r1").string());
  ASSERT_EQ(exported.exit_code, 0) << exported.output;
  EXPECT_NE(exported.output.find("samples.csv"), std::string::npos) << exported.output;
  const RigResult again =
      run_rig("export run 1 --db " + db.string() + " --out " + (dir / "r1").string());
  EXPECT_NE(again.exit_code, 0);
  EXPECT_NE(again.output.find("not empty (use --force"), std::string::npos) << again.output;
  EXPECT_EQ(run_rig("export run 1 --force --db " + db.string() + " --out " + (dir / "r1").string())
                .exit_code,
            0);

  const fs::path db2 = dir / "imported.db";
  const RigResult imported = run_rig("import " + (dir / "r1" / "samples.csv").string() + " --db " +
                                     db2.string() + " --name old --rate 90 --truth " +
                                     (dir / "r1" / "truth.csv").string() + " --analyze");
  ASSERT_EQ(imported.exit_code, 0) << imported.output;
  EXPECT_TRUE(imported.output.starts_with("run 1 ")) << imported.output;
  {
    db::Store store(db2);
    EXPECT_EQ(store.run(1)->status, db::RunStatus::kComplete);
    EXPECT_NE(imported.output.find(store.run(1)->uuid), std::string::npos);
  }
  ASSERT_EQ(
      run_rig("export run 1 --db " + db2.string() + " --out " + (dir / "i1").string()).exit_code,
      0);
  EXPECT_EQ(metrics_without_ids(slurp(dir / "i1" / "metrics.csv")),
            metrics_without_ids(slurp(dir / "r1" / "metrics.csv")));

  // Without truth: recorded, and analyze says it needs one.
  const RigResult no_truth = run_rig("import " + (dir / "r1" / "recording.bin").string() +
                                     " --db " + db2.string() + " --campaign lab");
  ASSERT_EQ(no_truth.exit_code, 0) << no_truth.output;
  EXPECT_TRUE(no_truth.output.starts_with("run 2 ")) << no_truth.output;
  EXPECT_NE(no_truth.output.find("need a truth"), std::string::npos) << no_truth.output;
  // The same file again, as a record: the stored run is reused, nothing new is written.
  const RigResult as_record = run_rig("import " + (dir / "r1" / "recording.bin").string() +
                                      " --db " + db2.string() + " --campaign lab --format json");
  ASSERT_EQ(as_record.exit_code, 0) << as_record.output;
  const nlohmann::json record = nlohmann::json::parse(as_record.out);
  EXPECT_EQ(record.at("run"), 2) << as_record.out;
  EXPECT_EQ(record.at("reused"), true) << as_record.out;
  EXPECT_EQ(record.at("truth"), false) << as_record.out;
  const RigResult refused = run_rig("analyze 2 --db " + db2.string());
  EXPECT_NE(refused.exit_code, 0);
  EXPECT_NE(refused.output.find("has no truth"), std::string::npos) << refused.output;

  // Static run: analyse, then noise export.
  ASSERT_EQ(run_rig("analyze 2 --db " + db.string()).exit_code, 0);
  const RigResult noise =
      run_rig("export noise 2 --db " + db.string() + " --kalibr " + (dir / "imu.yaml").string() +
              " --noise-json " + (dir / "n.json").string());
  ASSERT_EQ(noise.exit_code, 0) << noise.output;
  EXPECT_NE(slurp(dir / "imu.yaml").find("gyroscope_noise_density"), std::string::npos);
  EXPECT_NE(slurp(dir / "n.json").find("imurig-noise-model"), std::string::npos);
  // --out names a directory for both files, as `rig allan --out` does.
  const RigResult to_dir =
      run_rig("export noise 2 --db " + db.string() + " --out " + (dir / "noise").string());
  ASSERT_EQ(to_dir.exit_code, 0) << to_dir.output;
  EXPECT_EQ(slurp(dir / "noise" / "noise.json"), slurp(dir / "n.json"));
  EXPECT_EQ(slurp(dir / "noise" / "imu.yaml"), slurp(dir / "imu.yaml"));
  const RigResult no_model =
      run_rig("export noise 1 --db " + db.string() + " --kalibr " + (dir / "x.yaml").string());
  EXPECT_NE(no_model.exit_code, 0);
  EXPECT_NE(no_model.output.find("has no noise model"), std::string::npos) << no_model.output;

  const RigResult campaign =
      run_rig("export campaign last --db " + db.string() + " --out " + (dir / "c").string());
  ASSERT_EQ(campaign.exit_code, 0) << campaign.output;
  EXPECT_TRUE(fs::exists(dir / "c" / "manifest.json"));
  EXPECT_TRUE(fs::exists(dir / "c" / "runs.csv"));
  fs::remove_all(dir);
}

// docs/robustness.md, "Stuck states": an import campaign is not left running for a bare
// `rig resume` to trip over, importing the same bytes again reuses the run (and --analyze then
// completes a run a kill left recorded), and `rig analyze` completes an imported run.
TEST(CliExchange, ImportStatesNeverStick) {
  const fs::path dir = fresh_dir("cli_states");
  const fs::path db = dir / "rig.db";
  {
    db::Store store(db);
    analysis::testing::store_simulated(store, analysis::testing::turning_recording(), "rate-90",
                                       db::RunKind::kRotation, 90.0, 2.0,
                                       analysis::testing::kTurningRecordS);
  }
  ASSERT_EQ(
      run_rig("export run 1 --db " + db.string() + " --out " + (dir / "r1").string()).exit_code, 0);
  const fs::path db2 = dir / "imported.db";
  const std::string samples = (dir / "r1" / "samples.csv").string();
  const std::string truth = " --truth " + (dir / "r1" / "truth.csv").string();
  // As if `rig import --analyze` had been killed after storing the recording.
  ASSERT_EQ(run_rig("import " + samples + " --db " + db2.string() + truth).exit_code, 0);

  const RigResult resume = run_rig("resume --db " + db2.string());
  EXPECT_NE(resume.exit_code, 0);
  EXPECT_NE(resume.output.find("no campaign left to resume"), std::string::npos) << resume.output;
  EXPECT_EQ(resume.output.find("needs a name"), std::string::npos) << resume.output;

  const RigResult again =
      run_rig("import " + samples + " --db " + db2.string() + truth + " --analyze");
  ASSERT_EQ(again.exit_code, 0) << again.output;
  EXPECT_TRUE(again.output.starts_with("run 1 ")) << again.output;
  EXPECT_NE(again.output.find("already stored"), std::string::npos) << again.output;
  {
    db::Store store(db2);
    EXPECT_EQ(count_rows(store, "recordings"), 1);
    EXPECT_EQ(store.run(1)->status, db::RunStatus::kComplete);
    EXPECT_FALSE(store.load_analyses(1).empty());
    EXPECT_EQ(store.campaign(store.run(1)->campaign_id)->status, db::CampaignStatus::kStopped);
  }

  // A leftover `recorded` import completes with `rig analyze`.
  {
    std::ofstream(dir / "r1" / "copy.csv") << "# another file\n"
                                           << slurp(dir / "r1" / "samples.csv");
  }
  ASSERT_EQ(run_rig("import " + (dir / "r1" / "copy.csv").string() + " --db " + db2.string() +
                    truth + " --campaign lab")
                .exit_code,
            0);
  const RigResult analyzed = run_rig("analyze 2 --db " + db2.string());
  ASSERT_EQ(analyzed.exit_code, 0) << analyzed.output;
  {
    db::Store store(db2);
    EXPECT_EQ(store.run(2)->status, db::RunStatus::kComplete);
    EXPECT_TRUE(store.check_invariants().empty());
  }
  fs::remove_all(dir);
}

}  // namespace
}  // namespace imurig::exchange
