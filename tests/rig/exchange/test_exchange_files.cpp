// What the exports write (headers, row counts, the manifest's SHA-256 against the files) and
// what the importer refuses (a bad CSV line names file:line, a corrupt .BIN stores nothing, a
// truth that does not match the gyro samples), plus the output-directory rule.
#include <gtest/gtest.h>

#include <fmt/format.h>

#include <fstream>
#include <string>

#include "db/sha256.hpp"
#include "db/store.hpp"
#include "firmware-protocol/crc32.hpp"
#include "rig/analysis/stored_run.hpp"
#include "rig/exchange/campaign_export.hpp"
#include "rig/exchange/export_files.hpp"
#include "rig/exchange/run_export.hpp"
#include "rig/exchange/run_import.hpp"
#include "rig/io/text_file.hpp"
#include "tests/rig/analysis/stored_run_fixture.hpp"
#include "tests/rig/exchange/exchange_test_support.hpp"

namespace imurig::exchange {
namespace {

using namespace testing;
using analysis::testing::kTurningRecordS;
using analysis::testing::store_simulated;
using analysis::testing::turning_recording;

std::string first_line(const std::string& text) {
  return text.substr(0, text.find('\n'));
}

class ExchangeFiles : public ::testing::Test {
 protected:
  void SetUp() override {
    dir_ = fresh_dir("files");
    store_ = std::make_unique<db::Store>(dir_ / "rig.db");
    run_ = store_simulated(*store_, turning_recording(), "rate-90", db::RunKind::kRotation, 90.0,
                           2.0, kTurningRecordS)
               .run;
    analysis::StoredRunOptions o;
    o.pipeline.threads = 2;
    o.pipeline.estimators = {"eskf", "pcf"};
    o.store_estimates = true;
    analysis::analyse_stored_run(*store_, run_, o);
  }
  void TearDown() override {
    store_.reset();
    fs::remove_all(dir_);
  }
  fs::path dir_;
  std::unique_ptr<db::Store> store_;
  db::RunId run_ = 0;
};

TEST_F(ExchangeFiles, RunExportHasHeadersAndRowCounts) {
  const fs::path out = dir_ / "run";
  prepare_output_dir(out, false);
  const RunExport e = export_run(*store_, *store_->run(run_), out);
  const std::string samples = slurp(out / "samples.csv");
  EXPECT_EQ(first_line(samples), "t_s,gx,gy,gz,ax,ay,az,mx,my,mz");
  const module::DecodedRecording d = module::decode_recording(turning_recording().bytes);
  EXPECT_GE(csv_data_rows(samples), d.imu.gyr.size());
  const std::string truth = slurp(out / "truth.csv");
  EXPECT_TRUE(truth.starts_with("# imurig-truth {"));
  EXPECT_EQ(csv_data_rows(truth), turning_recording().truth.size());
  const std::string metrics = slurp(out / "metrics.csv");
  EXPECT_EQ(first_line(metrics), "analysis,estimator,init_mode,metric,value,unit");
  std::size_t metric_count = 0;
  for (const db::AnalysisRecord& a : store_->load_analyses(run_)) metric_count += a.metrics.size();
  EXPECT_EQ(csv_data_rows(metrics), metric_count);
  // Two estimators × two init modes, each with stored estimates: one CSV per analysis.
  std::size_t estimate_files = 0;
  for (const ExportedFile& f : e.files) {
    EXPECT_EQ(f.sha256, db::sha256_hex(slurp(out / f.name))) << f.name;
    EXPECT_EQ(f.bytes, fs::file_size(out / f.name)) << f.name;
    if (f.name.starts_with("estimates/")) {
      ++estimate_files;
      const std::string text = slurp(out / f.name);
      EXPECT_EQ(first_line(text), "t_s,qw,qx,qy,qz,bx,by,bz");
      EXPECT_EQ(*f.rows, d.imu.gyr.size()) << f.name;
    }
  }
  EXPECT_EQ(estimate_files, 4u);
  const nlohmann::json j = nlohmann::json::parse(slurp(out / "run.json"));
  EXPECT_EQ(j.at("format"), "imurig-run-export");
  EXPECT_EQ(j.at("run").at("name"), "rate-90");
  // The store's CRC-32 of the bytes (not the module's CRC-32C check value).
  EXPECT_EQ(j.at("recording").at("crc32"),
            fmt::format("{:08x}", fw::crc32(turning_recording().bytes)));
  EXPECT_EQ(j.at("analyses").size(), 4u);
  EXPECT_FALSE(j.at("calibrations").empty());
  EXPECT_TRUE(j.at("truth").at("summary").contains("b0_world_uT"));

  // Recomputed estimates reproduce the stored ones exactly and name the analysis they match.
  const fs::path re = dir_ / "recomputed";
  prepare_output_dir(re, false);
  RunExportOptions ro;
  ro.recompute_estimates = true;
  ro.pipeline.threads = 2;
  ro.pipeline.estimators = {"eskf", "pcf"};
  const RunExport r = export_run(*store_, *store_->run(run_), re, ro);
  const nlohmann::json& rj = r.run_json.at("recomputed_estimates");
  ASSERT_EQ(rj.size(), 4u);
  for (const auto& x : rj) {
    ASSERT_FALSE(x.at("same_params_as_analysis").is_null()) << x;
    const std::string stored =
        "estimates/" + std::to_string(x.at("same_params_as_analysis").get<long>()) + "_" +
        x.at("estimator").get<std::string>() + "_" + x.at("init_mode").get<std::string>() + ".csv";
    EXPECT_EQ(slurp(re / x.at("file").get<std::string>()), slurp(out / stored)) << stored;
  }

  // A second export into the same directory needs --force.
  EXPECT_THROW(prepare_output_dir(out, false), std::runtime_error);
  EXPECT_NO_THROW(prepare_output_dir(out, true));
}

TEST_F(ExchangeFiles, CampaignManifestShaMatchesTheFiles) {
  const fs::path out = dir_ / "campaign";
  prepare_output_dir(out, false);
  const db::CampaignRecord c = resolve_campaign(*store_, "last");
  const nlohmann::json m = export_campaign(*store_, c, out);
  const nlohmann::json disk = nlohmann::json::parse(slurp(out / "manifest.json"));
  EXPECT_EQ(disk, m);
  EXPECT_EQ(m.at("format"), "imurig-campaign-export");
  EXPECT_EQ(m.at("version"), 1);
  EXPECT_EQ(m.at("campaign").at("uuid"), c.uuid);
  EXPECT_EQ(m.at("sequence").at("sha256"), c.sequence_sha256);
  ASSERT_EQ(m.at("runs").size(), 1u);
  std::size_t checked = 0;
  for (const auto& r : m.at("runs")) {
    for (const auto& f : r.at("files")) {
      const std::string text = slurp(out / f.at("name").get<std::string>());
      EXPECT_EQ(f.at("sha256"), db::sha256_hex(text)) << f.at("name");
      EXPECT_EQ(f.at("bytes"), text.size());
      if (f.contains("rows")) {
        EXPECT_EQ(f.at("rows"), csv_data_rows(text));
      }
      ++checked;
    }
  }
  EXPECT_GE(checked, 8u);  // recording, samples, truth, 4 estimates, metrics, run.json
  for (const auto& f : m.at("files")) {
    EXPECT_EQ(f.at("sha256"), db::sha256_hex(slurp(out / f.at("name").get<std::string>())));
  }
  const std::string runs = slurp(out / "runs.csv");
  EXPECT_EQ(csv_data_rows(runs), 1u);
  EXPECT_NE(runs.find(",rate-90,rotation,90,analysed,,4,1,run-1-a1\n"), std::string::npos) << runs;
  EXPECT_EQ(resolve_campaign(*store_, c.name).id, c.id);
  EXPECT_EQ(resolve_campaign(*store_, c.uuid.substr(0, 6)).id, c.id);
  EXPECT_THROW(resolve_campaign(*store_, "no such"), std::runtime_error);
}

TEST_F(ExchangeFiles, ImportErrorsNameFileAndLineAndStoreNothing) {
  const std::int64_t runs_before = count_rows(*store_, "runs");
  const std::int64_t campaigns_before = count_rows(*store_, "campaigns");
  const auto error = [&](const ImportOptions& o) {
    try {
      import_recording(*store_, o);
    } catch (const std::exception& e) {
      return std::string(e.what());
    }
    return std::string("no error");
  };
  // A bad CSV line.
  const fs::path bad_csv = dir_ / "bad.csv";
  spit(bad_csv, "t_s,gx,gy,gz,ax,ay,az,mx,my,mz\n0,0,0,0,0,0,9.8,,,\n0.01,0,x,0,0,0,9.8,,,\n");
  ImportOptions o;
  o.file = bad_csv;
  const std::string csv_error = error(o);
  EXPECT_NE(csv_error.find(bad_csv.string() + ":3:"), std::string::npos) << csv_error;
  EXPECT_NE(csv_error.find("'gy'"), std::string::npos) << csv_error;

  // A corrupt .BIN: header block damaged.
  std::vector<std::uint8_t> bytes = turning_recording().bytes;
  for (std::size_t i = 8; i < 64; ++i) bytes[i] ^= 0x5a;
  const fs::path bad_bin = dir_ / "BAD.BIN";
  spit(bad_bin, std::string(bytes.begin(), bytes.end()));
  o.file = bad_bin;
  const std::string bin_error = error(o);
  EXPECT_NE(bin_error.find("BAD.BIN: not a module recording file that decodes"), std::string::npos)
      << bin_error;
  // Not a recording at all.
  spit(bad_bin, "hello");
  EXPECT_NE(error(o).find("nothing stored"), std::string::npos);

  // A truth that does not match the gyro samples.
  const fs::path good = dir_ / "good.csv";
  spit(good, "t_s,gx,gy,gz,ax,ay,az,mx,my,mz\n0,0,0,0,0,0,9.8,,,\n0.01,0,0,0,0,0,9.8,,,\n");
  const fs::path truth = dir_ / "truth.csv";
  spit(truth,
       "t_s,qw,qx,qy,qz,rate_rad_s,in_motion,bx,by,bz\n0,1,0,0,0,0,0,,,\n0.02,1,0,0,0,0,0,,,\n");
  o.file = good;
  o.truth = truth;
  EXPECT_EQ(
      error(o),
      truth.string() + ": truth row 2 at t_s 0.02 is not at the recording's gyro sample time 0.01");
  // Unknown extension; static with truth.
  o.file = dir_ / "x.txt";
  EXPECT_NE(error(o).find("unknown file type"), std::string::npos);
  o.file = good;
  o.kind = db::RunKind::kStatic;
  EXPECT_NE(error(o).find("static run has no truth"), std::string::npos);

  EXPECT_EQ(count_rows(*store_, "runs"), runs_before);
  EXPECT_EQ(count_rows(*store_, "campaigns"), campaigns_before);
  EXPECT_EQ(count_rows(*store_, "recordings"), 1);
  EXPECT_TRUE(store_->check_invariants().empty());
}

TEST_F(ExchangeFiles, ImportWithoutTruthStaysRecordedAndAnalyzeSaysItNeedsOne) {
  const fs::path out = dir_ / "run";
  prepare_output_dir(out, false);
  export_run(*store_, *store_->run(run_), out);
  ImportOptions o;
  o.file = out / "samples.csv";
  o.name = "old-experiment";
  o.campaign = "march";
  const ImportResult first = import_recording(*store_, o);
  EXPECT_TRUE(first.new_campaign);
  EXPECT_EQ(first.run.status, db::RunStatus::kRecorded);
  EXPECT_FALSE(first.truth);
  try {
    analysis::analyse_stored_run(*store_, first.run.id, {});
    ADD_FAILURE() << "analysed without a truth";
  } catch (const analysis::PipelineError& e) {
    EXPECT_NE(std::string(e.what()).find("has no truth"), std::string::npos) << e.what();
  }
  // Importing the same bytes again stores no second copy: the run is reused
  // (docs/robustness.md).
  const std::int64_t recordings = count_rows(*store_, "recordings");
  const ImportResult again = import_recording(*store_, o);
  EXPECT_TRUE(again.reused);
  EXPECT_EQ(again.run.id, first.run.id);
  EXPECT_EQ(count_rows(*store_, "recordings"), recordings);
  // Another file into the same campaign adds a run to it.
  {
    std::ofstream(out / "samples2.csv") << "# a second file\n"
                                        << io::read_text_file(out / "samples.csv");
  }
  o.file = out / "samples2.csv";
  const ImportResult second = import_recording(*store_, o);
  EXPECT_FALSE(second.new_campaign);
  EXPECT_FALSE(second.reused);
  EXPECT_EQ(second.campaign, first.campaign);
  EXPECT_EQ(second.run.campaign_run_number, 2);
  // An import campaign is never left running (a bare `rig resume` would pick it up).
  EXPECT_EQ(store_->campaign(first.campaign)->status, db::CampaignStatus::kStopped);
  EXPECT_TRUE(store_->check_invariants().empty());
}

}  // namespace
}  // namespace imurig::exchange
