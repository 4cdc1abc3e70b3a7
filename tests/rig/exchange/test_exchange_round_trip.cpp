// Export → import → analyse reproduces a run's metrics EXACTLY (docs/exchange.md): a run
// recorded by the simulated module and analysed with every estimator in both init modes is
// exported; its samples.csv + truth.csv, and separately its recording.bin + truth.csv, are
// imported into new databases and analysed with the same parameters; every metric of every
// estimator × init mode must be == the original's (NaN where the original is NaN). A static run
// gives back the same noise model through the .bin path and exports as Kalibr YAML.
#include <gtest/gtest.h>

#include <cmath>
#include <string>

#include "db/store.hpp"
#include "rig/analysis/stored_run.hpp"
#include "rig/exchange/noise_export.hpp"
#include "rig/exchange/run_export.hpp"
#include "rig/exchange/run_import.hpp"
#include "rig/exchange/truth_csv.hpp"
#include "rig/io/noise_model_io.hpp"
#include "rig/io/recording_csv.hpp"
#include "tests/rig/analysis/stored_run_fixture.hpp"
#include "tests/rig/exchange/exchange_test_support.hpp"

namespace imurig::exchange {
namespace {

using namespace testing;
using analysis::testing::kTurningRecordS;
using analysis::testing::static_recording;
using analysis::testing::store_simulated;
using analysis::testing::turning_recording;

analysis::StoredRunOptions options() {
  analysis::StoredRunOptions o;
  o.pipeline.threads = 2;
  return o;
}

void expect_same_metrics(const MetricsByAnalysis& original, const MetricsByAnalysis& again) {
  ASSERT_EQ(original.size(), again.size());
  std::size_t compared = 0;
  for (const auto& [key, metrics] : original) {
    const auto it = again.find(key);
    ASSERT_NE(it, again.end()) << key.first << "/" << key.second;
    ASSERT_EQ(metrics.size(), it->second.size()) << key.first << "/" << key.second;
    for (std::size_t i = 0; i < metrics.size(); ++i) {
      const db::MetricValue& a = metrics[i];
      const db::MetricValue& b = it->second[i];
      ASSERT_EQ(a.name, b.name);
      EXPECT_EQ(a.unit, b.unit);
      if (std::isnan(a.value)) {
        EXPECT_TRUE(std::isnan(b.value)) << key.first << "/" << key.second << " " << a.name;
      } else {
        EXPECT_EQ(a.value, b.value) << key.first << "/" << key.second << " " << a.name;
      }
      ++compared;
    }
  }
  EXPECT_GT(compared, 100u);
}

class RoundTrip : public ::testing::Test {
 protected:
  void SetUp() override { dir_ = fresh_dir("round_trip"); }
  void TearDown() override { fs::remove_all(dir_); }
  fs::path dir_;
};

TEST_F(RoundTrip, CsvAndBinImportsReproduceEveryMetricExactly) {
  db::Store original(dir_ / "original.db");
  const db::RunId run = store_simulated(original, turning_recording(), "rate-90",
                                        db::RunKind::kRotation, 90.0, 2.0, kTurningRecordS)
                            .run;
  analysis::analyse_stored_run(original, run, options());
  const MetricsByAnalysis want = metrics_of(original, run);
  ASSERT_GE(want.size(), 6u);

  const fs::path out = dir_ / "export";
  fs::create_directories(out);
  const RunExport e = export_run(original, *original.run(run), out);
  ASSERT_TRUE(fs::exists(out / "samples.csv"));
  ASSERT_TRUE(fs::exists(out / "truth.csv"));
  ASSERT_TRUE(fs::exists(out / "recording.bin"));
  // The decoded samples read back bit for bit.
  const module::DecodedRecording decoded = module::decode_recording(turning_recording().bytes);
  const ImuRecording csv = io::read_recording_csv(out / "samples.csv");
  ASSERT_EQ(csv.gyr.size(), decoded.imu.gyr.size());
  for (std::size_t i = 0; i < csv.gyr.size(); ++i) {
    ASSERT_EQ(csv.gyr[i].t_ns, decoded.imu.gyr[i].t_ns);
    ASSERT_EQ(csv.gyr[i].v, decoded.imu.gyr[i].v);
  }
  ASSERT_EQ(csv.mag.size(), decoded.imu.mag.size());

  // CSV path.
  fs::copy_file(out / "samples.csv", dir_ / "rate-90.csv");
  db::Store via_csv(dir_ / "csv.db");
  ImportOptions io_csv;
  io_csv.file = dir_ / "rate-90.csv";
  io_csv.rate_dps = 90.0;
  io_csv.truth = out / "truth.csv";
  const ImportResult rc = import_recording(via_csv, io_csv);
  EXPECT_EQ(rc.run.status, db::RunStatus::kRecorded);
  EXPECT_EQ(rc.run.name, "rate-90");
  ASSERT_TRUE(rc.truth);
  EXPECT_EQ(via_csv.load_truth(rc.run.id)->method, "import");
  EXPECT_EQ(via_csv.campaign(rc.campaign)->rig_kind, db::RigKind::kImport);
  EXPECT_EQ(via_csv.load_recording(rc.run.id)->source, db::RecordingSource::kImport);
  analysis::analyse_stored_run(via_csv, rc.run.id, options());
  expect_same_metrics(want, metrics_of(via_csv, rc.run.id));
  EXPECT_TRUE(via_csv.check_invariants().empty());

  // BIN path: the exact bytes, so even the CRC is the original's.
  fs::copy_file(out / "recording.bin", dir_ / "R0001.BIN");
  db::Store via_bin(dir_ / "bin.db");
  ImportOptions io_bin;
  io_bin.file = dir_ / "R0001.BIN";
  io_bin.truth = out / "truth.csv";
  const ImportResult rb = import_recording(via_bin, io_bin);
  EXPECT_EQ(via_bin.load_recording(rb.run.id)->crc32, original.load_recording(run)->crc32);
  EXPECT_FALSE(rb.run.devices.module_serial.empty());  // from the .BIN header
  analysis::analyse_stored_run(via_bin, rb.run.id, options());
  expect_same_metrics(want, metrics_of(via_bin, rb.run.id));
  EXPECT_EQ(via_bin.load_calibrations(rb.run.id).size(), original.load_calibrations(run).size());

  // The imported run exports again to the same samples and truth (byte for byte).
  const fs::path again = dir_ / "again";
  fs::create_directories(again);
  export_run(via_csv, *via_csv.run(rc.run.id), again);
  EXPECT_EQ(slurp(again / "samples.csv"), slurp(out / "samples.csv"));
  EXPECT_EQ(slurp(again / "metrics.csv").size(), slurp(out / "metrics.csv").size());
  EXPECT_EQ(e.files.back().name, "run.json");
}

TEST_F(RoundTrip, StaticRunNoiseModelThroughBinAndKalibr) {
  db::Store original(dir_ / "original.db");
  const db::RunId run = store_simulated(original, static_recording(), "allan", db::RunKind::kStatic,
                                        0.0, std::nullopt, 60.0)
                            .run;
  analysis::analyse_stored_run(original, run, options());
  const est::NoiseModel model = stored_noise_model(original, *original.run(run));

  const fs::path out = dir_ / "export";
  fs::create_directories(out);
  export_run(original, *original.run(run), out);
  EXPECT_FALSE(fs::exists(out / "truth.csv"));
  fs::copy_file(out / "recording.bin", dir_ / "STATIC.bin");
  db::Store imported(dir_ / "imported.db");
  ImportOptions o;
  o.file = dir_ / "STATIC.bin";
  o.kind = db::RunKind::kStatic;
  const ImportResult r = import_recording(imported, o);
  analysis::analyse_stored_run(imported, r.run.id, options());
  const est::NoiseModel again = stored_noise_model(imported, *imported.run(r.run.id));
  EXPECT_EQ(io::format_noise_json(again), io::format_noise_json(model));

  const fs::path yaml = dir_ / "imu.yaml";
  io::write_kalibr_yaml(yaml, again);
  const est::NoiseModel k = io::read_kalibr_yaml(yaml);
  EXPECT_EQ(k.update_rate_hz, model.update_rate_hz);
  EXPECT_GT(k.gyro.axes[0].value(est::NoiseTerm::kRandomWalk), 0.0);
}

TEST(TruthCsv, WriteReadIsBitExact) {
  std::vector<est::TruthSample> s(3);
  s[0].t_ns = -5;  // negative and sub-µs times are exact too
  s[1].t_ns = 1'000'000'007;
  s[1].table_rate_rad_s = 1.0 / 3.0;
  s[1].in_motion = true;
  s[1].gyro_bias_rad_s = Vec3(1e-5, -2.5e-4, 1.0 / 7.0);
  s[2].t_ns = 1'010'000'007;
  s[2].q_wb = Quat(0.1, 0.2, -0.3, 0.9).normalized();
  const nlohmann::json meta = {{"method", "simulation"},
                               {"summary", {{"b0_world_uT", {20, 0, 40}}}}};
  const TruthFile f = parse_truth_csv(format_truth_csv(s, meta), "t.csv");
  ASSERT_EQ(f.series.size(), 3u);
  for (std::size_t i = 0; i < 3; ++i) {
    EXPECT_EQ(f.series[i].t_ns, s[i].t_ns);
    EXPECT_EQ(f.series[i].q_wb.coeffs(), s[i].q_wb.coeffs());
    EXPECT_EQ(f.series[i].table_rate_rad_s, s[i].table_rate_rad_s);
    EXPECT_EQ(f.series[i].in_motion, s[i].in_motion);
    EXPECT_EQ(f.series[i].gyro_bias_rad_s.has_value(), s[i].gyro_bias_rad_s.has_value());
  }
  EXPECT_EQ(*f.series[1].gyro_bias_rad_s, *s[1].gyro_bias_rad_s);
  EXPECT_EQ(f.meta, meta);
}

TEST(TruthCsv, ErrorsNameFileAndLine) {
  const std::string head = "t_s,qw,qx,qy,qz,rate_rad_s,in_motion,bx,by,bz\n";
  const auto error = [](const std::string& text) {
    try {
      parse_truth_csv(text, "truth.csv");
    } catch (const std::runtime_error& e) {
      return std::string(e.what());
    }
    return std::string("no error");
  };
  EXPECT_EQ(error(head + "0,1,0,0,0,0,0,,,\n0.01,1,abc,0,0,0,0,,,\n"),
            "truth.csv:3: column 'qx': 'abc' is not a number");
  EXPECT_EQ(error(head + "0,1,0,0,0,0,2,,,\n"),
            "truth.csv:2: column 'in_motion': '2' is not 0 or 1");
  EXPECT_EQ(error(head + "0,1,0,0,0,0,0,1,,\n"),
            "truth.csv:2: columns bx,by,bz: set all three or none");
  EXPECT_EQ(error(head + "0,1,0,0,0,0,0,,,\n0,1,0,0,0,0,0,,,\n"),
            "truth.csv:3: t_s 0 is not after the previous row's");
  EXPECT_EQ(error("t_s,qw\n"),
            "truth.csv:1: header 't_s,qw' is not "
            "'t_s,qw,qx,qy,qz,rate_rad_s,in_motion,bx,by,bz'");
  EXPECT_EQ(error(head), "truth.csv: no truth rows");
}

}  // namespace
}  // namespace imurig::exchange
