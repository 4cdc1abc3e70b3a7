// Data safety (docs/robustness.md, "Data safety", cases 1–26): rig removes or overwrites only what
// it created. For every command that writes files — the simulated SD card of `rig run --sim`, `rig
// resume --sim`, `rig sim` and `rig module --sim-dir`, `--out` of exports (with and without
// --force), reports and module pulls, and `--db` — a target holding files of the user's is
// either refused with an error naming the path or written beside them; the user's files survive.
#include <gtest/gtest.h>

#include <filesystem>
#include <string>

#include "db/store.hpp"
#include "rig/exchange/export_files.hpp"
#include "rig/io/owned_dir.hpp"
#include "rig/io/text_file.hpp"
#include "rig/sim/module/sd_card_dir.hpp"
#include "tests/robustness/robustness_support.hpp"

namespace imurig::robustness_test {
namespace {

// A user's directory: a thesis in a subfolder, notes beside it.
fs::path users_folder(const fs::path& dir) {
  const fs::path v = dir / "V";
  fs::create_directories(v / "sub");
  write_all(v / "sub" / "thesis.tex", "\\documentclass{article} % years of work\n");
  write_all(v / "notes.txt", "keep me\n");
  return v;
}

std::string smoke_run(const fs::path& db, const std::string& extra) {
  return "run smoke --sim --quiet --threads 1 --db " + db.string() + " " + extra;
}

TEST(DataSafetySdCard, RunRefusesAFolderOfTheUsersAndLeavesItAlone) {
  const fs::path dir = scratch_dir("sd_foreign");
  const fs::path v = users_folder(dir);
  const auto before = tree_of(v);
  const RigResult r = run_rig(smoke_run(dir / "v.db", "--sd-dir " + v.string()));
  EXPECT_EQ(r.exit_code, 3) << r.out << r.err;
  EXPECT_TRUE(contains(r.err, "--sd-dir " + v.string() + ": not a simulated SD card")) << r.err;
  EXPECT_TRUE(contains(r.err, "notes.txt")) << r.err;  // the first entry that is not the card's
  expect_all_survive(before, v);
  EXPECT_FALSE(fs::exists(v / std::string(sim::kSdCardMarker)));
  EXPECT_FALSE(fs::exists(dir / "v.db"));  // refused before the database is created
}

TEST(DataSafetySdCard, RunRefusesAFileAsTheCard) {
  const fs::path dir = scratch_dir("sd_file");
  write_all(dir / "card", "a file, not a folder\n");
  const RigResult r = run_rig(smoke_run(dir / "v.db", "--sd-dir " + (dir / "card").string()));
  EXPECT_EQ(r.exit_code, 3) << r.out << r.err;
  EXPECT_TRUE(contains(r.err, (dir / "card").string() + ": exists and is not a directory"))
      << r.err;
  EXPECT_TRUE(fs::is_regular_file(dir / "card"));
  EXPECT_EQ(slurp(dir / "card"), "a file, not a folder\n");
}

TEST(DataSafetySdCard, TheDefaultCardBesideTheDatabaseIsCheckedToo) {
  const fs::path dir = scratch_dir("sd_default");
  fs::create_directories(dir / "v.db.sim-sd");
  write_all(dir / "v.db.sim-sd" / "notes.txt", "mine\n");
  const RigResult r = run_rig(smoke_run(dir / "v.db", ""));
  EXPECT_EQ(r.exit_code, 3) << r.out << r.err;
  EXPECT_TRUE(contains(r.err, (dir / "v.db.sim-sd").string())) << r.err;
  EXPECT_EQ(slurp(dir / "v.db.sim-sd" / "notes.txt"), "mine\n");
}

TEST(DataSafetySdCard, AMarkedCardIsReusedAndOnlyItsCardFilesAreRemoved) {
  const fs::path dir = scratch_dir("sd_marked");
  const fs::path sd = dir / "sd";
  RigResult r = run_rig(smoke_run(dir / "a.db", "--sd-dir " + sd.string()));
  ASSERT_EQ(r.exit_code, 0) << r.out << r.err;
  EXPECT_TRUE(fs::is_regular_file(sd / std::string(sim::kSdCardMarker)));
  EXPECT_TRUE(fs::exists(sd / "R0000001.IMR"));
  // Files put there afterwards, even one with a name the card could list, are not the card's.
  write_all(sd / "notes.txt", "mine\n");
  write_all(sd / "NOTES.TXT", "mine too\n");
  r = run_rig(smoke_run(dir / "b.db", "--sd-dir " + sd.string()));
  ASSERT_EQ(r.exit_code, 0) << r.out << r.err;
  EXPECT_EQ(slurp(sd / "notes.txt"), "mine\n");
  EXPECT_EQ(slurp(sd / "NOTES.TXT"), "mine too\n");
  EXPECT_TRUE(fs::exists(sd / "R0000001.IMR"));  // the new campaign's first recording
}

TEST(DataSafetySdCard, AFolderOfCardFilesOnlyIsAdoptedAndMarked) {
  const fs::path dir = scratch_dir("sd_adopt");
  const fs::path sd = dir / "old-card";
  fs::create_directories(sd);
  write_all(sd / "R0000007.IMR", "an old recording");
  write_all(sd / "R0000007.INF", "its summary");
  const RigResult r = run_rig(smoke_run(dir / "a.db", "--sd-dir " + sd.string()));
  ASSERT_EQ(r.exit_code, 0) << r.out << r.err;
  EXPECT_TRUE(fs::is_regular_file(sd / std::string(sim::kSdCardMarker)));
}

TEST(DataSafetySdCard, ResumeRefusesAFolderOfTheUsers) {
  const fs::path dir = scratch_dir("sd_resume");
  const fs::path db_path = dir / "r.db";
  {
    // An interrupted simulated campaign: created, its run still pending.
    db::Store store(db_path);
    db::NewCampaign c;
    c.name = "smoke";
    c.sequence_path = "smoke.toml";
    c.sequence_text = slurp(fs::path(IMURIG_SEQUENCES_DIR) / "smoke.toml");
    c.program_version = "test";
    db::NewRun run;
    run.name = "smoke-90dps";
    run.rate_dps = 90.0;
    run.record_s = 30.0;
    store.create_campaign(c, std::span(&run, 1));
  }
  const fs::path v = users_folder(dir);
  const auto before = tree_of(v);
  const RigResult r =
      run_rig("resume --sim --quiet --db " + db_path.string() + " --sd-dir " + v.string());
  EXPECT_EQ(r.exit_code, 3) << r.out << r.err;
  EXPECT_TRUE(contains(r.err, "--sd-dir " + v.string() + ": not a simulated SD card")) << r.err;
  expect_all_survive(before, v);
}

TEST(DataSafetySdCard, RigSimRefusesAFolderOfTheUsers) {
  const fs::path dir = scratch_dir("sd_rigsim");
  const fs::path v = users_folder(dir);
  const auto before = tree_of(v);
  const RigResult r = run_rig("sim --duration 1 --sd-dir " + v.string(), "timeout 60");
  EXPECT_EQ(r.exit_code, 3) << r.out << r.err;
  EXPECT_TRUE(contains(r.err, "--sd-dir " + v.string() + ": not a simulated SD card")) << r.err;
  expect_all_survive(before, v);
}

TEST(DataSafetySdCard, RigModuleRefusesAFolderOfTheUsers) {
  const fs::path dir = scratch_dir("sd_module");
  const fs::path v = users_folder(dir);
  const auto before = tree_of(v);
  const RigResult r = run_rig("module --port sim: --sim-dir " + v.string() + " list");
  EXPECT_EQ(r.exit_code, 3) << r.out << r.err;
  EXPECT_TRUE(contains(r.err, "--sim-dir " + v.string() + ": not a simulated SD card")) << r.err;
  expect_all_survive(before, v);
}

TEST(DataSafetySdCard, RigModuleDeletesOnlyTheCardsOwnFiles) {
  const fs::path dir = scratch_dir("sd_module_delete");
  const std::string module = "module --port sim: --sim-dir " + (dir / "sd").string() + " ";
  ASSERT_EQ(run_rig(module + "record r1 --duration 2").exit_code, 0);
  write_all(dir / "sd" / "NOTES.TXT", "mine\n");
  RigResult r = run_rig(module + "delete NOTES.TXT");
  EXPECT_NE(r.exit_code, 0) << r.out << r.err;  // not a recording of the card
  r = run_rig(module + "delete r1");
  EXPECT_EQ(r.exit_code, 0) << r.out << r.err;
  EXPECT_FALSE(fs::exists(dir / "sd" / "R0000001.IMR"));
  EXPECT_EQ(slurp(dir / "sd" / "NOTES.TXT"), "mine\n");
}

TEST(DataSafetyOut, ModulePullLeavesTheUsersPartAndTmpFilesAlone) {
  const fs::path dir = scratch_dir("pull");
  const std::string module = "module --port sim: --sim-dir " + (dir / "sd").string() + " ";
  ASSERT_EQ(run_rig(module + "record r1 --duration 2").exit_code, 0);
  write_all(dir / "r1.imr.part", "my part\n");
  write_all(dir / "r1.imr.tmp", "my tmp\n");
  const RigResult r = run_rig(module + "pull r1 --out " + (dir / "r1.imr").string());
  EXPECT_EQ(r.exit_code, 0) << r.out << r.err;
  EXPECT_TRUE(fs::is_regular_file(dir / "r1.imr"));
  EXPECT_EQ(slurp(dir / "r1.imr.part"), "my part\n");
  EXPECT_EQ(slurp(dir / "r1.imr.tmp"), "my tmp\n");
}

TEST(DataSafetyOut, ExportWithoutForceRefusesAFolderWithFiles) {
  const fs::path dir = scratch_dir("export_plain");
  const fs::path v = users_folder(dir);
  const auto before = tree_of(v);
  const RigResult r =
      run_rig("export run last --db " + smoke_database().string() + " --out " + v.string());
  EXPECT_EQ(r.exit_code, 3) << r.out << r.err;
  EXPECT_TRUE(contains(r.err, "--out " + v.string() + ": directory is not empty")) << r.err;
  expect_all_survive(before, v);
  EXPECT_EQ(tree_of(v).size(), before.size());
}

TEST(DataSafetyOut, ExportWithForceWritesBesideTheUsersFiles) {
  const fs::path dir = scratch_dir("export_force");
  const fs::path v = users_folder(dir);
  const auto before = tree_of(v);
  const std::string args =
      "export run last --force --db " + smoke_database().string() + " --out " + v.string();
  RigResult r = run_rig(args);
  ASSERT_EQ(r.exit_code, 0) << r.out << r.err;
  EXPECT_TRUE(fs::is_regular_file(v / "run.json"));
  expect_all_survive(before, v);
  r = run_rig(args);  // again: the earlier export's files are rig's own and replaced
  ASSERT_EQ(r.exit_code, 0) << r.out << r.err;
  expect_all_survive(before, v);
}

TEST(DataSafetyOut, ExportWithForceNeverReplacesAFileItDidNotWrite) {
  const fs::path dir = scratch_dir("export_clash");
  const fs::path v = users_folder(dir);
  write_all(v / "run.json", "{\"mine\": true}\n");
  const auto before = tree_of(v);
  const RigResult r =
      run_rig("export run last --force --db " + smoke_database().string() + " --out " + v.string());
  EXPECT_EQ(r.exit_code, 3) << r.out << r.err;
  EXPECT_TRUE(contains(r.err, "run.json exists and was not written by rig export")) << r.err;
  expect_all_survive(before, v);
}

TEST(DataSafetyOut, CampaignExportWithForceKeepsTheUsersFiles) {
  const fs::path dir = scratch_dir("export_campaign");
  const fs::path v = users_folder(dir);
  const auto before = tree_of(v);
  const RigResult r = run_rig("export campaign last --force --db " + smoke_database().string() +
                              " --out " + v.string());
  ASSERT_EQ(r.exit_code, 0) << r.out << r.err;
  EXPECT_TRUE(fs::is_regular_file(v / "manifest.json"));
  expect_all_survive(before, v);
}

TEST(DataSafetyOut, ExportToAFileIsRefused) {
  const fs::path dir = scratch_dir("export_file");
  write_all(dir / "out", "mine\n");
  const RigResult r = run_rig("export run last --db " + smoke_database().string() + " --out " +
                              (dir / "out").string());
  EXPECT_EQ(r.exit_code, 3) << r.out << r.err;
  EXPECT_TRUE(contains(r.err, "exists and is not a directory")) << r.err;
  EXPECT_EQ(slurp(dir / "out"), "mine\n");
}

TEST(DataSafetyOut, ReportRefusesAFolderOfTheUsers) {
  const fs::path dir = scratch_dir("report_foreign");
  const fs::path v = users_folder(dir);
  const auto before = tree_of(v);
  const RigResult r =
      run_rig("report last --threads 1 --db " + smoke_database().string() + " --out " + v.string());
  EXPECT_EQ(r.exit_code, 3) << r.out << r.err;
  EXPECT_TRUE(contains(r.err, "--out " + v.string() + ": the directory is not empty")) << r.err;
  expect_all_survive(before, v);
  EXPECT_EQ(tree_of(v).size(), before.size());
}

TEST(DataSafetyOut, ReportRewritesItsOwnFolderAndKeepsWhatTheUserAdded) {
  const fs::path dir = scratch_dir("report_again");
  const fs::path out = dir / "report";
  const std::string args =
      "report last --threads 1 --db " + smoke_database().string() + " --out " + out.string();
  RigResult r = run_rig(args);
  ASSERT_EQ(r.exit_code, 0) << r.out << r.err;
  write_all(out / "my-notes.md", "my comments on the report\n");
  r = run_rig(args);
  ASSERT_EQ(r.exit_code, 0) << r.out << r.err;
  EXPECT_EQ(slurp(out / "my-notes.md"), "my comments on the report\n");
  EXPECT_TRUE(fs::is_regular_file(out / "index.html"));
}

TEST(DataSafetyOut, CalibrateRefusesAFolderOfTheUsers) {
  const fs::path dir = scratch_dir("calibrate_out");
  const fs::path v = users_folder(dir);
  const auto before = tree_of(v);
  const RigResult r = run_rig("calibrate bias --input " + corpus("good.csv").string() +
                              " --window-s 1 --out " + v.string());
  EXPECT_EQ(r.exit_code, 3) << r.out << r.err;
  EXPECT_TRUE(contains(r.err, "--out " + v.string() + ": the directory is not empty")) << r.err;
  expect_all_survive(before, v);
  EXPECT_EQ(tree_of(v).size(), before.size());
}

TEST(DataSafetyDb, ATextFileGivenAsTheDatabaseIsLeftAlone) {
  const fs::path dir = scratch_dir("db_text");
  write_all(dir / "notes.txt", "not a database\n");
  RigResult r = run_rig(smoke_run(dir / "notes.txt", ""));
  EXPECT_EQ(r.exit_code, 3) << r.out << r.err;
  EXPECT_TRUE(contains(
      r.err, "--db " + (dir / "notes.txt").string() + ": exists and is not an SQLite database"))
      << r.err;
  EXPECT_FALSE(fs::exists(dir / "notes.txt.sim-sd"));  // refused before the card is made
  r = run_rig("import " + corpus("good.csv").string() + " --db " + (dir / "notes.txt").string());
  EXPECT_EQ(r.exit_code, 3) << r.out << r.err;
  r = run_rig("query runs --db " + (dir / "notes.txt").string());
  EXPECT_NE(r.exit_code, 0) << r.out << r.err;
  EXPECT_EQ(slurp(dir / "notes.txt"), "not a database\n");
  EXPECT_EQ(tree_of(dir).size(), 1u);  // no -wal, -shm or card beside it
}

// The library rules behind the commands above.
TEST(DataSafetyRules, AnOutputDirectoryIsNewEmptyOrRigsOwn) {
  const fs::path dir = scratch_dir("claim");
  io::claim_output_dir(dir / "new", "--out");
  EXPECT_TRUE(fs::is_regular_file(dir / "new" / std::string(io::kOutputDirMarker)));
  io::claim_output_dir(dir / "new", "--out");  // marked: fine again
  const fs::path v = users_folder(dir);
  try {
    io::claim_output_dir(v, "--out");
    FAIL() << "a folder of the user's was claimed";
  } catch (const std::runtime_error& e) {
    EXPECT_TRUE(contains(e.what(), "--out " + v.string() + ": the directory is not empty"))
        << e.what();
  }
  EXPECT_FALSE(fs::exists(v / std::string(io::kOutputDirMarker)));
}

TEST(DataSafetyRules, AtomicWritesNeverReuseAnExistingTemporaryName) {
  const fs::path dir = scratch_dir("tmpname");
  write_all(dir / "out.csv.tmp", "mine\n");
  io::write_text_file(dir / "out.csv", "a,b\n1,2\n");
  EXPECT_EQ(slurp(dir / "out.csv"), "a,b\n1,2\n");
  EXPECT_EQ(slurp(dir / "out.csv.tmp"), "mine\n");
  EXPECT_EQ(tree_of(dir).size(), 2u);
}

TEST(DataSafetyRules, CardFileNamesAreTheFirmwaresOnly) {
  EXPECT_TRUE(sim::is_card_file_name("R0000001.IMR"));
  EXPECT_TRUE(sim::is_card_file_name("R0000123.INF"));
  for (const char* name : {"NOTES.TXT", "R000001.IMR", "r0000001.imr", "R0000001.IMRX",
                           "R000000A.IMR", ".imurig-sim-sd", "R0000001.BIN"}) {
    EXPECT_FALSE(sim::is_card_file_name(name)) << name;
  }
  const fs::path dir = scratch_dir("card_rules");
  EXPECT_EQ(sim::claim_sd_card_dir(dir / "a", "--sd-dir"), sim::SdCardClaim::kCreated);
  EXPECT_EQ(sim::claim_sd_card_dir(dir / "a", "--sd-dir"), sim::SdCardClaim::kMarked);
  fs::create_directories(dir / "b");
  EXPECT_EQ(sim::claim_sd_card_dir(dir / "b", "--sd-dir"), sim::SdCardClaim::kEmpty);
  fs::create_directories(dir / "c");
  write_all(dir / "c" / "R0000001.IMR", "x");
  EXPECT_EQ(sim::claim_sd_card_dir(dir / "c", "--sd-dir"), sim::SdCardClaim::kAdopted);
  // A marker of someone else's making (wrong content) is not rig's marker.
  fs::create_directories(dir / "d");
  write_all(dir / "d" / std::string(sim::kSdCardMarker), "not rig's\n");
  EXPECT_THROW(sim::claim_sd_card_dir(dir / "d", "--sd-dir"), std::invalid_argument);
  EXPECT_EQ(slurp(dir / "d" / std::string(sim::kSdCardMarker)), "not rig's\n");
  write_all(dir / "a" / "keep.txt", "mine");
  EXPECT_EQ(sim::clear_sd_card(dir / "a"), 0u);
  write_all(dir / "a" / "R0000002.INF", "card's");
  EXPECT_EQ(sim::clear_sd_card(dir / "a"), 1u);
  EXPECT_EQ(slurp(dir / "a" / "keep.txt"), "mine");
}

}  // namespace
}  // namespace imurig::robustness_test
